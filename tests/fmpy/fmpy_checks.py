"""FMPy checks of the rollerscrew FMU, driven by tests/suite/fmu.rs.

Usage: python fmpy_checks.py CHECK FMU ARGS_JSON
Prints one JSON object on stdout; the Rust test derives the expected values and asserts.
Every check runs inside this one host process: an FMU that aborted the host would end it
without the JSON, and the Rust test fails on that.
"""

import contextlib
import io
import json
import math
import sys
import time
from ctypes import byref

import numpy as np
import fmpy
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.logging import addLoggerProxy
from fmpy.validation import validate_fmu

OUTPUTS = ["x_nut", "v_nut", "omega_s", "x", "F_friction", "T_friction", "flanks_in_contact"]


def columns(result):
    return {name: [float(v) for v in result[name]] for name in result.dtype.names}


def describe(fmu, _args):
    problems = validate_fmu(fmu)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        fmpy.dump(fmu, causalities=["input", "output", "parameter"])
    md = read_model_description(fmu)
    variables = [
        {
            "name": v.name,
            "causality": v.causality,
            "variability": v.variability,
            "type": v.type,
            "unit": v.unit,
            "start": v.start,
            "min": v.min,
            "max": v.max,
            "description": v.description,
        }
        for v in md.modelVariables
    ]
    return {
        "problems": [str(p) for p in problems],
        "dump": buf.getvalue(),
        "variables": variables,
        "fmi_version": md.fmiVersion,
        "co_simulation": md.coSimulation is not None,
        "model_exchange": md.modelExchange is not None,
    }


def signal(spec, stop_time, interval):
    """A structured input array for simulate_fmu: a sine of F_a sampled on the output grid."""
    n = int(round(stop_time / interval))
    t = np.arange(n + 1) * interval
    values = spec["mean"] + spec["amplitude"] * np.sin(2 * math.pi * spec["freq"] * t)
    sig = np.zeros(n + 1, dtype=[("time", np.float64), (spec["name"], np.float64)])
    sig["time"] = t
    sig[spec["name"]] = values
    return sig


def simulate(fmu, args):
    kwargs = {}
    if "sine" in args:
        kwargs["input"] = signal(args["sine"], args["stop_time"], args["output_interval"])
    start = time.perf_counter()
    r = simulate_fmu(
        fmu,
        stop_time=args["stop_time"],
        output_interval=args["output_interval"],
        start_values=args.get("start_values", {}),
        output=OUTPUTS,
        **kwargs,
    )
    return {"columns": columns(r), "seconds": time.perf_counter() - start}


class Host:
    """One instance driven by hand, with its own logger collecting messages."""

    def __init__(self, unzipdir, md, name):
        self.messages = []
        self.md = md
        self.vrs = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}

        def logger(_env, _name, status, _category, message):
            self.messages.append({"status": status, "message": message.decode("utf-8")})

        self._logger = fmi2CallbackLoggerTYPE(logger)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        addLoggerProxy(byref(self.callbacks))
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate(callbacks=self.callbacks)
        self.t = 0.0

    def set(self, values):
        for name, value in values.items():
            vr = [self.vrs[name]]
            kind = self.types[name]
            if kind == "Real":
                self.fmu.setReal(vr, [value])
            elif kind == "Integer":
                self.fmu.setInteger(vr, [int(value)])
            else:
                self.fmu.setBoolean(vr, [bool(value)])

    def init(self, values):
        self.fmu.setupExperiment(startTime=0.0)
        self.set(values)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.t = 0.0

    def outputs(self):
        reals = [n for n in OUTPUTS if self.types[n] == "Real"]
        vals = self.fmu.getReal([self.vrs[n] for n in reals])
        out = dict(zip(reals, vals))
        out["flanks_in_contact"] = self.fmu.getInteger([self.vrs["flanks_in_contact"]])[0]
        return out

    def step(self, h):
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h

    def run(self, values, steps, h):
        """Initialises with `values` (parameters and inputs), steps `steps` times, returns the
        outputs at every communication point."""
        self.init(values)
        rows = [self.outputs()]
        for _ in range(steps):
            self.step(h)
            rows.append(self.outputs())
        return rows

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def two_instances(fmu, args):
    md = read_model_description(fmu)
    unzipdir = extract(fmu)
    a_vals, b_vals = args["a"], args["b"]
    steps, h = args["steps"], args["h"]
    # Side by side: one process, one loaded library, steps interleaved.
    a, b = Host(unzipdir, md, "a"), Host(unzipdir, md, "b")
    a.init(a_vals)
    b.init(b_vals)
    rows_a, rows_b = [a.outputs()], [b.outputs()]
    for _ in range(steps):
        a.step(h)
        b.step(h)
        rows_a.append(a.outputs())
        rows_b.append(b.outputs())
    a.free()
    b.free()
    # Each alone.
    solo_a = Host(unzipdir, md, "solo_a")
    alone_a = solo_a.run(a_vals, steps, h)
    solo_a.free()
    solo_b = Host(unzipdir, md, "solo_b")
    alone_b = solo_b.run(b_vals, steps, h)
    solo_b.free()
    return {"side_a": rows_a, "side_b": rows_b, "alone_a": alone_a, "alone_b": alone_b}


def reset(fmu, args):
    md = read_model_description(fmu)
    unzipdir = extract(fmu)
    host = Host(unzipdir, md, "r")
    first = host.run(args["values"], args["steps"], args["h"])
    host.fmu.terminate()
    host.fmu.reset()
    second = host.run(args["values"], args["steps"], args["h"])
    # Re-initialisation after a reset with other values, then back again.
    host.fmu.terminate()
    host.fmu.reset()
    other = host.run(args["other"], args["steps"], args["h"])
    host.fmu.terminate()
    host.fmu.reset()
    third = host.run(args["values"], args["steps"], args["h"])
    host.free()
    return {"first": first, "second": second, "other": other, "third": third}


def errors(fmu, args):
    md = read_model_description(fmu)
    unzipdir = extract(fmu)
    out = {}
    # A parameter outside its range at initialisation.
    for case, values in args["bad_parameters"].items():
        host = Host(unzipdir, md, "bad_" + case)
        status = None
        try:
            host.init(values)
        except FMICallException as e:
            status = e.status
        # The instance may still be reset and used with a valid value.
        host.fmu.reset()
        recovered = host.run(args["good"], 2, 1e-4)[-1]
        host.free()
        out[case] = {"status": status, "messages": host.messages, "recovered": recovered}
    # A NaN input during a step.
    for name in ["omega_in", "F_a"]:
        host = Host(unzipdir, md, "nan_" + name)
        host.run(args["good"], 2, 1e-4)
        host.set({name: float("nan")})
        status = None
        try:
            host.step(1e-4)
        except FMICallException as e:
            status = e.status
        # After the error: terminate, reset and free are still accepted.
        host.fmu.terminate()
        host.fmu.reset()
        host.fmu.freeInstance()
        out["nan_" + name] = {"status": status, "messages": host.messages}
    out["host_alive"] = True
    return out


def bench(fmu, args):
    """Wall time of simulate_fmu on the extracted FMU (best of `repeats`), with 1 ms
    communication steps; the FMU is unpacked and its description read once, outside the timing."""
    unzipdir = extract(fmu)
    md = read_model_description(fmu)
    best = math.inf
    for _ in range(args["repeats"]):
        start = time.perf_counter()
        simulate_fmu(
            unzipdir,
            model_description=md,
            stop_time=args["stop_time"],
            output_interval=args["output_interval"],
            start_values=args["start_values"],
            output=OUTPUTS,
        )
        best = min(best, time.perf_counter() - start)
    return {"seconds": best}


CHECKS = {
    "describe": describe,
    "simulate": simulate,
    "two_instances": two_instances,
    "reset": reset,
    "errors": errors,
    "bench": bench,
}

if __name__ == "__main__":
    check, fmu, args = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
    result = CHECKS[check](fmu, args)
    result["fmpy_version"] = fmpy.__version__
    print(json.dumps(result))
