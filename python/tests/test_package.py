"""The Python package against the command-line tool of the same tree (issue 30).

The expected values here are never the package's own: every result is compared with the
tool's ``--json`` output for the same inputs (bit for bit: the same text), every error with the
tool's own error line, and the arrays with the JSON lists they are read from.
"""

import glob
import json
import math
import os
import pathlib
import signal
import threading
import time

import numpy as np
import pytest

import rollerscrew
from conftest import ROOT, cli

# Two screws: the embedded default (contact angle 45 deg), and one at 34.4 deg (0.6 rad) with
# a 10 um clearance and the paper's error model, so that an angle other than 45 deg and a
# non-default config pass through the package too.
SCREWS = {
    "default": {},
    "angle_0.6": {"contact_angle": 0.6, "clearance": 10e-6, "error_model": "paper"},
}

# (method, keyword arguments, the tool's arguments for the same run). Sized for the test
# suite's 10 minutes: runs that stay in contact (frf under a mean load above the amplitude),
# the minimum Monte Carlo of robust (100 draws).
CASES = [
    ("parameters", {}, ["params"]),
    ("kinematics", {"omega": 62.8}, ["kinematics", "--omega", "62.8"]),
    ("step", {"omega": 62.8, "load": 16e3, "t_end": 0.02},
     ["step", "--omega", "62.8", "--load", "16000.0", "--t-end", "0.02", "--ramp", "0.0"]),
    ("friction", {"omega": 62.8, "load": 16e3, "t_end": 0.02},
     ["friction", "--omega", "62.8", "--load", "16000.0", "--t-end", "0.02"]),
    ("stiffness", {"freqs": [100.0, 500.0], "amplitude": 16e3},
     ["stiffness", "--freqs", "100,500", "--amplitude", "16000", "--mean-load", "0"]),
    ("frf", {"freqs": (100.0, 300.0), "amplitude": 16e3, "mean_load": 20e3},
     ["frf", "--freqs", "100:300", "--amplitude", "16000", "--mean-load", "20000"]),
    ("linearise", {"mean_load": 16e3}, ["linearise", "--mean-load", "16000"]),
    ("compare", {"freqs": [100.0, 500.0], "amplitude": 16e3, "mean_load": 20e3},
     ["compare", "--freqs", "100,500", "--amplitude", "16000", "--mean-load", "20000"]),
    ("loads", {"load": 16e3, "curve": (1e3, 16e3, 4)},
     ["loads", "--load", "16000", "--curve", "1000:16000:4"]),
    ("ratings", {"load": 16e3}, ["ratings", "--load", "16000"]),
    ("errors", {"load": 16e3, "samples": 100}, ["errors", "--load", "16000", "--samples", "100"]),
    ("optimise", {"verify": False}, ["optimise", "--no-verify"]),
    ("robust", {"samples": 100}, ["robust", "--samples", "100"]),
]


# The wall-clock figures a result carries (optimise's `timings`, robust's `seconds`, a
# report's `runtime_s`): the only values that differ between two runs of the same inputs.
WALL_TIME_KEYS = {"timings", "seconds", "runtime_s"}


def without_wall_times(v):
    if isinstance(v, dict):
        return {k: without_wall_times(x) for k, x in v.items() if k not in WALL_TIME_KEYS}
    if isinstance(v, list):
        return [without_wall_times(x) for x in v]
    return v


def has_wall_times(v):
    if isinstance(v, dict):
        return any(k in WALL_TIME_KEYS or has_wall_times(x) for k, x in v.items())
    if isinstance(v, list):
        return any(has_wall_times(x) for x in v)
    return False


def assert_same_json(text, want_text):
    """The same JSON text, or (where it carries wall times) the same text of everything else:
    json.dumps of the parsed objects, whose floats come from the same digits."""
    got, want = json.loads(text), json.loads(want_text)
    if has_wall_times(want):
        assert json.dumps(without_wall_times(got)) == json.dumps(without_wall_times(want))
    else:
        assert text == want_text


@pytest.mark.parametrize("screw", list(SCREWS))
@pytest.mark.parametrize("method,kwargs,args", CASES, ids=[c[0] for c in CASES])
def test_every_method_gives_the_tools_json_bit_for_bit(screw, method, kwargs, args, tmp_path):
    s = rollerscrew.Screw(**SCREWS[screw])
    r = getattr(s, method)(**kwargs)
    status, out, err = cli(args, s.toml(), tmp_path)
    assert status == 0, err
    assert_same_json(r.json, out)
    # ... and the parsed object is the JSON's.
    assert without_wall_times(r.to_dict()) == without_wall_times(json.loads(out))


def fixture_summary():
    """summary.json of the Rust suite's shared default report for the binary of this tree
    (tests/suite/common/default_report.rs: key of the binary's size and modification time), or
    None when the suite has not produced it."""
    b = ROOT / "target" / "release" / "rollerscrew"
    st = b.stat()
    key = f"{st.st_size:x}-{st.st_mtime_ns:x}"
    p = ROOT / "target" / "release" / "test-fixtures" / f"default-report-{key}" / "summary.json"
    return p if p.is_file() else None


def test_the_report_is_the_tools_report(tmp_path):
    out = tmp_path / "rep"
    r = rollerscrew.Screw().report(out=str(out), cache=False)
    ref = fixture_summary()
    if ref is None:
        status, _, err = cli(["report", "--out", str(tmp_path / "cli"), "--quiet", "--no-cache"],
                             None, tmp_path)
        assert status == 0, err
        ref = tmp_path / "cli" / "summary.json"
    assert_same_json(r.json, ref.read_text())
    assert json.loads((out / "summary.json").read_text()).keys() == r.to_dict().keys()
    assert (out / "index.html").is_file()


def test_arrays_have_the_dtype_and_shape_of_their_json_lists():
    s = rollerscrew.Screw()
    st = s.stiffness(freqs=[100.0, 200.0, 400.0], amplitude=16e3)
    assert isinstance(st, rollerscrew.StiffnessResult)
    raw = st.to_dict()["points"]
    for col in ("f", "k", "k_elastic", "k_pp", "phase"):
        a = getattr(st, col)
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == (3,)
        assert a.tolist() == [p[col] for p in raw]
    assert st.converged.dtype == bool and st.cycles.dtype == np.int64
    assert st.points.k.tolist() == st.k.tolist()

    lin = s.linearise(mean_load=16e3)
    ev = lin.eigenvalues
    raw = lin.to_dict()["eigenvalues"]
    assert ev.dtype == np.complex128 and ev.shape == (len(raw),)
    assert [[z.real, z.imag] for z in ev] == raw
    assert lin.modes.f.dtype == np.float64 and len(lin.modes) == len(lin.to_dict()["modes"])

    lo = s.loads(load=16e3)
    n = lo.to_dict()
    assert lo.threads.screw_force.shape == (len(n["threads"]),)
    assert lo.rollers.roller.dtype == np.int64
    # The per-roller loads add up to the thread loads of each roller (a sum, not a copy).
    for r in lo.rollers:
        per = [t["screw_force"] for t in n["threads"] if t["roller"] == r["roller"]]
        assert math.isclose(sum(per), r["screw_force"], rel_tol=1e-12, abs_tol=1e-9)


def test_tables_become_dataframes():
    r = rollerscrew.Screw().loads(load=16e3)
    df = r.to_dataframe("threads")
    assert list(df.columns) == list(r.to_dict()["threads"][0].keys())
    assert len(df) == len(r.to_dict()["threads"])
    assert np.array_equal(df["screw_force"].to_numpy(), r.threads.screw_force)


@pytest.mark.parametrize("overrides", [
    {},
    {"contact_angle": 0.6, "clearance": 10e-6, "error_model": "paper"},
    {"preload": 2000.0, "preload_method": "double_nut", "rollers": 6, "sd": "IT6"},
    # A table given in part, and a preload: the ratings read which keys were given (the
    # catalogue rating, the operating point's source), so a round trip must keep them.
    {"design_limits": {"mean_load": 2000.0}, "preload": 500.0},
])
def test_a_screws_params_give_the_same_screw_back(overrides):
    s = rollerscrew.Screw(**overrides)
    p = s.params()
    assert set(p) <= set(overrides) | {"clearance", "preload"}
    again = rollerscrew.Screw(**p)
    assert again.params() == p
    # The whole resolved set with its derived quantities, and an analysis that reads which
    # keys were given.
    assert s.parameters().to_dict() == again.parameters().to_dict()
    assert s.ratings(load=16e3).json == again.ratings(load=16e3).json


def test_numpy_values_are_taken_as_their_python_values(tmp_path):
    s = rollerscrew.Screw(clearance=np.float64(10e-6), rollers=np.int64(5))
    r = s.stiffness(freqs=np.array([100.0, 200.0]), amplitude=np.float64(16e3))
    status, out, err = cli(["stiffness", "--freqs", "100,200", "--amplitude", "16000"],
                           s.toml(), tmp_path)
    assert status == 0, err
    assert r.json == out
    with pytest.raises(ValueError, match="^clearance: nan"):
        rollerscrew.Screw(clearance=float("nan"))


def test_from_toml_reads_the_file_the_tool_reads(tmp_path):
    cfg = ROOT / "examples" / "configs" / "it7_50um.toml"
    s = rollerscrew.Screw.from_toml(cfg)
    status, out, err = cli(["params"], cfg.read_text(), tmp_path)
    assert status == 0, err
    assert s.parameters().json == out
    # Overrides lie over the file's keys.
    t = rollerscrew.Screw.from_toml(cfg, seed=7)
    assert t.params()["seed"] == 7
    assert {k: v for k, v in t.params().items() if k != "seed"} == \
        {k: v for k, v in s.params().items() if k != "seed"}


@pytest.mark.parametrize("overrides,method,kwargs,args", [
    ({"clearance": -1e-6}, "parameters", {}, ["params"]),
    ({"rollers": 0}, "parameters", {}, ["params"]),
    ({"contact_angle": 2.0}, "parameters", {}, ["params"]),
    ({"no_such_key": 1.0}, "parameters", {}, ["params"]),
    ({}, "stiffness", {"freqs": [-5.0], "amplitude": 16e3},
     ["stiffness", "--freqs", "-5", "--amplitude", "16000"]),
    ({}, "loads", {"load": float("nan")}, ["loads", "--load", "nan"]),
    ({}, "stiffness", {"freqs": [100.0], "amplitude": 16e3, "sweep": "sideways"},
     ["stiffness", "--freqs", "100", "--amplitude", "16000", "--sweep", "sideways"]),
])
def test_bad_input_raises_value_error_with_the_tools_line(overrides, method, kwargs, args, tmp_path):
    s = rollerscrew.Screw(**overrides)
    with pytest.raises(ValueError) as e:
        getattr(s, method)(**kwargs)
    status, _, err = cli(args, s.toml(), tmp_path)
    assert status == 2
    lines = err.strip().splitlines()
    assert lines[-1] == f"rollerscrew: {e.value}"


def test_solver_errors_have_their_own_class():
    # No input the tool accepts makes one of its solvers fail on this tree (every flag and
    # config value is range-checked first, and the analyses report unconverged points in
    # their results instead of failing), so the class is checked here and the mapping of a
    # run's failure kinds to exceptions by the bad-input and Ctrl-C tests.
    assert issubclass(rollerscrew.SolverError, RuntimeError)
    assert not issubclass(rollerscrew.SolverError, ValueError)
    assert rollerscrew.SolverError.__module__.endswith("_native")


def test_a_report_into_a_missing_directory_is_bad_input_with_the_tools_line(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    out = blocker / "rep"
    with pytest.raises(ValueError) as e:
        rollerscrew.Screw().report(out=str(out), cache=False)
    status, _, err = cli(["report", "--out", str(out), "--quiet", "--no-cache"], None, tmp_path)
    assert status == 2
    assert err.strip().splitlines()[-1] == f"rollerscrew: {e.value}"


def test_progress_callback_sees_the_work_done():
    seen = []
    rollerscrew.Screw().stiffness(freqs=[10.0, 20.0, 50.0, 100.0], amplitude=16e3,
                                  progress=lambda d, n, m: seen.append((d, n, m)))
    assert seen, "the callback was called"
    done, total, msg = seen[-1]
    assert total == 4 and done == 4 and msg == "stiffness"
    assert all(d <= (n or d) for d, n, _ in seen)
    assert [d for d, _, _ in seen] == sorted(d for d, _, _ in seen)


def test_a_run_inside_a_progress_callback_is_refused_and_the_outer_run_stops():
    def cb(done, total, msg):
        rollerscrew.Screw().kinematics()  # raises: the outer run holds the lock

    with pytest.raises(RuntimeError, match="inside another run"):
        rollerscrew.Screw().stiffness(freqs=[10.0, 12.0], amplitude=16e3, progress=cb)
    # The package is usable at once.
    assert rollerscrew.Screw().kinematics().to_dict()["omega_s"] == 62.8


def test_the_gil_is_released_during_a_run():
    # A Python thread keeps counting while the analysis runs in the main thread.
    counts = []
    stop = threading.Event()

    def count():
        n = 0
        while not stop.is_set():
            n += 1
            time.sleep(0.001)
        counts.append(n)

    t = threading.Thread(target=count)
    t.start()
    t0 = time.monotonic()
    rollerscrew.Screw().stiffness(freqs=[10.0, 12.0, 15.0], amplitude=16e3, progress=False)
    elapsed = time.monotonic() - t0
    stop.set()
    t.join()
    # At 1 ms per count the thread, if never blocked, counts about elapsed / 1 ms; held out by
    # the GIL for the whole run it would count a handful.
    assert counts[0] > 0.2 * elapsed / 0.001


def test_ctrl_c_stops_a_long_run_cleanly(tmp_path):
    # SIGINT to ourselves half a second into a report: KeyboardInterrupt, no report written,
    # and the package usable again at once. Python's own SIGINT handler is installed for the
    # test: a process started with SIGINT ignored (a background job of a shell without job
    # control, nohup) inherits SIG_IGN, and Python then leaves the signal ignored, so the
    # report would run to its end whatever the package does.
    out = tmp_path / "rep"
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            rollerscrew.Screw().report(out=str(out), cache=False)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert not out.exists()
    assert not list(tmp_path.glob("rep*"))
    r = rollerscrew.Screw().kinematics()
    assert r.to_dict()["omega_s"] == 62.8
