"""rollerscrew: the dynamic stiffness of a planetary roller screw, from Python.

The analyser of the ``rollerscrew`` command-line tool (the bond-graph model of the paper,
Hertz contact, LuGre friction, clearance, machining errors, the thread network) as a Python
package: a :class:`Screw` is a parameter set; its methods are the tool's commands and return
:class:`Result` objects carrying the commands' JSON keys as attributes, arrays as NumPy
arrays. Every result is the command's ``--json`` object byte for byte (``Result.json``), from
the same code. Units are SI: m, N, N/m, Hz, s, rad (speeds of ``omega`` in rad/s).

    >>> import rollerscrew
    >>> s = rollerscrew.Screw()                     # the embedded default (the paper's screw)
    >>> r = s.stiffness(freqs=[100.0], amplitude=16e3)
    >>> r.k                                         # N/m, one per frequency
    array([...])
    >>> rollerscrew.Screw(clearance=10e-6, contact_angle=0.6).loads(load=8e3).rollers

Errors: bad input raises ``ValueError`` with the command-line tool's one line (the field and
the reason); a failed solver ``rollerscrew.SolverError``; Ctrl-C stops a long run cleanly
(``KeyboardInterrupt``). Analyses release the GIL; runs in one process are one at a time.
"""

from __future__ import annotations

import json
import math
import numbers
import os
import sys
import threading
import time
from typing import Any, Callable, Dict, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._result import LineariseResult, LoadsResult, Result, StiffnessResult, Table

__all__ = ["Screw", "Result", "Table", "StiffnessResult", "LineariseResult", "LoadsResult",
           "SolverError", "__version__"]

SolverError = _native.SolverError
__version__ = _native.version()

#: A progress callback: (work units done, units in all or None, the study running).
ProgressCallback = Callable[[int, Optional[int], str], None]

_RUN_LOCK = threading.Lock()
# Set while this thread runs a command: a progress callback that starts another run would wait
# on the lock forever.
_IN_RUN = threading.local()
_POLL_S = 0.1
_BAR_AFTER_S = 1.0


def _is_bool(v: Any) -> bool:
    return isinstance(v, (bool, np.bool_))


def _flag_value(v: Any) -> str:
    """A flag's value as the command line takes it: a float by its shortest round-trip digits
    (``repr`` of the Python float: the tool parses back the same bits), an integer as is, a list
    comma-joined; NumPy scalars and arrays as their Python values."""
    if isinstance(v, np.ndarray):
        v = v.tolist()
    elif isinstance(v, np.generic):
        v = v.item()
    if _is_bool(v):
        raise TypeError("a boolean is a switch, not a value")
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        return repr(float(v))
    if isinstance(v, (list, tuple)):
        return ",".join(_flag_value(x) for x in v)
    return str(v)


def _plain(v: Any, key: str = "") -> Any:
    """A config value as JSON takes it (NumPy scalars and arrays as Python values); a
    non-finite number is bad input naming its key, as the tool's config check would."""
    if isinstance(v, np.ndarray):
        v = v.tolist()
    elif isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, Mapping):
        return {k: _plain(x, f"{key}.{k}" if key else str(k)) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x, key) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        raise ValueError(f"{key}: {v} is not a finite number")
    return v


def _overrides_json(overrides: Mapping[str, Any]) -> str:
    return json.dumps(_plain(dict(overrides)))


class _Bar:
    """A one-line text bar on stderr, shown once a run has lasted more than a second."""

    def __init__(self) -> None:
        self.shown = False

    def __call__(self, done: int, total: Optional[int], message: str) -> None:
        if not sys.stderr.isatty():
            return
        width = 30
        if total:
            filled = int(width * min(done, total) / total)
            bar = "#" * filled + "-" * (width - filled)
            text = f"\r{message or 'running'} [{bar}] {done}/{total}"
        else:
            text = f"\r{message or 'running'} ..."
        sys.stderr.write(text)
        sys.stderr.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            sys.stderr.write("\r" + " " * 79 + "\r")
            sys.stderr.flush()


def _run(args: Sequence[str], config: str, progress: Union[None, bool, ProgressCallback],
         kind: type = Result) -> Result:
    """Runs one command (``args`` after the program name) on ``config``; see :class:`Screw`."""
    # run_json adds `--json` itself (the one place that makes a run print its JSON object).
    argv = ["rollerscrew", *args]
    if getattr(_IN_RUN, "active", False):
        raise RuntimeError("a rollerscrew run cannot start inside another run's progress callback")
    with _RUN_LOCK:
        job = _native.start(argv, config)
        _IN_RUN.active = True
        t0 = time.monotonic()
        bar = _Bar() if progress is None or progress is True else None
        callback: Optional[ProgressCallback] = progress if callable(progress) else None
        text = None
        try:
            while text is None:
                text = job.wait(_POLL_S)
                done, total, msg = job.progress()
                if callback is not None:
                    callback(done, total, msg)
                elif bar is not None and text is None and time.monotonic() - t0 > _BAR_AFTER_S:
                    bar(done, total, msg)
        except BaseException:
            # Ctrl-C (raised by Python's signal check, or by the run itself after a stop
            # request), or an error of the progress callback: the run is asked to stop, and
            # it ends before the lock is freed, so that no run outlives its call. A second
            # Ctrl-C while it winds down is taken too (the binding refuses a new run until
            # the old one has ended).
            _native.cancel()
            while True:
                try:
                    if job.wait(_POLL_S) is not None:
                        break
                except (KeyboardInterrupt, ValueError, SolverError, OSError):
                    break
            raise
        finally:
            _IN_RUN.active = False
            if bar is not None:
                bar.close()
    return kind.from_json(text)


def _flags_like(overrides: Mapping[str, Any]) -> Dict[str, Any]:
    """Keyword overrides as the tool's override flags act: a positive ``preload`` without a
    ``clearance`` sets the clearance to 0, and a positive ``clearance`` without a ``preload``
    the preload to 0 (``--preload`` replaces the clearance, ``--clearance`` ... the preload)."""
    o = dict(overrides)
    p, b = o.get("preload"), o.get("clearance")
    if p is not None and "clearance" not in o and float(p) > 0.0:
        o["clearance"] = 0.0
    if b is not None and "preload" not in o and float(b) > 0.0:
        o["preload"] = 0.0
    return o


def _given_part(resolved: Any, given: Any) -> Any:
    """The part of ``resolved`` (the resolved inputs) under the keys of ``given`` (the config's
    own keys), tables recursively."""
    if isinstance(given, dict) and isinstance(resolved, dict):
        return {k: _given_part(resolved[k], g) for k, g in given.items() if k in resolved}
    return resolved


class Screw:
    """A planetary roller screw: the embedded default with the given config keys changed.

    ``Screw(**overrides)`` takes the config keys of the command-line tool's TOML files as
    keyword arguments (SI units: ``clearance`` in m, ``preload`` in N, ``contact_angle`` in
    rad, ``d_s`` in m, ...; tables such as ``design_limits`` as dicts); ``Screw(config)`` a dict
    of them; :meth:`from_toml` a config file. :meth:`params` gives the resolved set back as a
    dict, so ``Screw(**screw.params())`` is the same screw.

    Every method runs one command of the tool and returns its :class:`Result`. ``progress``
    (every method): ``None`` shows a text bar on a terminal once a run lasts more than a
    second, ``False`` nothing, a callable is called as ``progress(done, total, study)``
    about ten times a second.
    """

    def __init__(self, config: Optional[Mapping[str, Any]] = None, **overrides: Any):
        text = _native.config_toml(None, _overrides_json(config or {}))
        self._toml = _native.config_toml(text, _overrides_json(_flags_like(overrides)))

    @classmethod
    def from_toml(cls, path: Union[str, "os.PathLike[str]"], **overrides: Any) -> "Screw":
        """The screw of the config file at ``path`` (TOML, as ``--config``), with ``overrides``
        laid over its keys (a table merges key by key; ``preload`` replaces a clearance and
        ``clearance`` a preload, as the tool's ``--preload`` and ``--clearance`` do)."""
        with open(path, encoding="utf-8") as f:
            text = f.read()
        s = cls.__new__(cls)
        s._toml = _native.config_toml(text, _overrides_json(_flags_like(overrides)))
        return s

    @classmethod
    def from_dict(cls, config: Mapping[str, Any]) -> "Screw":
        """The screw of a dict of config keys (as ``Screw(**config)``)."""
        return cls(config)

    def toml(self) -> str:
        """The config text every run of this screw reads (as a ``--config`` file)."""
        return self._toml

    def with_(self, **overrides: Any) -> "Screw":
        """A copy with ``overrides`` laid over this screw's config (as :meth:`from_toml`)."""
        s = type(self).__new__(type(self))
        s._toml = _native.config_toml(self._toml, _overrides_json(_flags_like(overrides)))
        return s

    def _cmd(self, args: Sequence[str], progress: Any = None, kind: type = Result) -> Any:
        return _run(args, self._toml, progress, kind)

    @staticmethod
    def _flags(**flags: Any) -> list:
        out = []
        for name, v in flags.items():
            if v is None or (_is_bool(v) and not v):
                continue
            flag = "--" + name.replace("_", "-")
            if _is_bool(v):
                out.append(flag)
            else:
                out.extend([flag, _flag_value(v)])
        return out

    # -- parameters ----------------------------------------------------------------------

    def parameters(self) -> Result:
        """``params``: the resolved parameter set with the derived quantities (stiffnesses N/m,
        masses kg, inertias kg m^2, ...) and ``inputs``, the resolved config."""
        return self._cmd(["params"], False)

    def params(self) -> Dict[str, Any]:
        """The config keys this screw sets, with their resolved values (an accuracy grade such
        as ``sd = "IT5"`` as its metres), as a dict: ``Screw(**screw.params())`` is the same
        screw, the same keys given (some analyses read which keys a config gave: a catalogue
        load rating, the operating point's source). Every key, given or defaulted, is
        ``parameters().inputs``."""
        resolved = self.parameters().to_dict()["inputs"]
        given = json.loads(_native.config_json(self._toml))
        return _given_part(resolved, given)

    # -- the commands --------------------------------------------------------------------

    def kinematics(self, omega: float = 62.8, *, progress: Any = None) -> Result:
        """Kinematic velocities at screw speed ``omega`` (rad/s)."""
        return self._cmd(["kinematics", *self._flags(omega=omega)], progress)

    def step(self, omega: float, load: float, t_end: Optional[float] = None, ramp: float = 0.0,
             *, progress: Any = None) -> Result:
        """A step (or ramp over ``ramp`` s) of screw speed ``omega`` (rad/s) under axial
        ``load`` (N), run for ``t_end`` s (default: the ramp plus 20 ringing decay times)."""
        return self._cmd(["step", *self._flags(omega=omega, load=load, t_end=t_end, ramp=ramp)], progress)

    def friction(self, omega: float, load: float, t_end: Optional[float] = None,
                 *, progress: Any = None) -> Result:
        """The friction force (N) after a step of screw speed ``omega`` (rad/s) under ``load`` (N)."""
        return self._cmd(["friction", *self._flags(omega=omega, load=load, t_end=t_end)], progress)

    def stiffness(self, freqs: Sequence[float], amplitude: float, mean_load: float = 0.0,
                  max_cycles: Optional[int] = None, sweep: Optional[str] = None,
                  *, progress: Any = None) -> Result:
        """Nonlinear dynamic stiffness (N/m) at each frequency of ``freqs`` (Hz) under a
        harmonic axial force of ``amplitude`` (N) about ``mean_load`` (N), from time runs;
        ``sweep`` ``"up"``/``"down"`` starts each point from the previous one."""
        return self._cmd(["stiffness", *self._flags(freqs=list(freqs), amplitude=amplitude,
                                                     mean_load=mean_load, max_cycles=max_cycles,
                                                     sweep=sweep)], progress, StiffnessResult)

    def frf(self, freqs: Tuple[float, float], amplitude: float, mean_load: float = 0.0,
            harmonics: Optional[int] = None, at: Optional[Sequence[float]] = None,
            stability: bool = True, *, progress: Any = None) -> Result:
        """The periodic-response branch over ``freqs = (lo, hi)`` (Hz) by harmonic balance
        (shooting across a clearance), with Floquet stability unless ``stability`` is False;
        ``at`` lists frequencies (Hz) where every solution of the branch is reported."""
        lo, hi = freqs
        return self._cmd(["frf", "--freqs", f"{_flag_value(float(lo))}:{_flag_value(float(hi))}",
                          *self._flags(amplitude=amplitude, mean_load=mean_load,
                                       harmonics=harmonics,
                                       at=None if at is None else list(at),
                                       no_stability=not stability)], progress)

    def linearise(self, mean_load: float, omega: float = 0.0, *, progress: Any = None) -> Result:
        """Linearisation at the equilibrium under ``mean_load`` (N), screw speed ``omega``
        (rad/s): eigenvalues (1/s, complex), modes (Hz), static stiffness (N/m)."""
        return self._cmd(["linearise", *self._flags(mean_load=mean_load, omega=omega)], progress,
                         LineariseResult)

    def compare(self, freqs: Sequence[float], amplitude: float, mean_load: float,
                *, progress: Any = None) -> Result:
        """The linearised against the nonlinear response at ``freqs`` (Hz)."""
        return self._cmd(["compare", *self._flags(freqs=list(freqs), amplitude=amplitude,
                                                   mean_load=mean_load)], progress)

    def loads(self, load: float, curve: Optional[Tuple[float, float, int]] = None,
              *, progress: Any = None) -> Result:
        """Static load distribution over threads and rollers under axial ``load`` (N);
        ``curve = (lo, hi, n)`` adds the load-deflection curve at n loads (N)."""
        c = None
        if curve is not None:
            lo, hi, n = curve
            if isinstance(n, float) and not n.is_integer():
                raise ValueError(f"--curve: the count {n} is not a whole number")
            c = f"{_flag_value(float(lo))}:{_flag_value(float(hi))}:{_flag_value(int(n))}"
        return self._cmd(["loads", *self._flags(load=load, curve=c)], progress, LoadsResult)

    def ratings(self, load: Optional[float] = None, duty: Optional[str] = None,
                speed: Optional[float] = None, *, progress: Any = None) -> Result:
        """Load ratings, life, contact pressure, buckling, critical speed and efficiency
        under a one-step duty ``load`` (N) at ``speed`` (rpm), or a duty-cycle TOML file."""
        return self._cmd(["ratings", *self._flags(load=load, duty=duty, speed=speed)], progress)

    def errors(self, load: float, samples: int = 200, *, progress: Any = None) -> Result:
        """Monte Carlo of the machining errors' effect on the static stiffness at ``load`` (N)."""
        return self._cmd(["errors", *self._flags(load=load, samples=samples)], progress)

    def optimise(self, verify: bool = True, robust: bool = False, quantile: Optional[float] = None,
                 samples: Optional[int] = None, target_stiffness: Optional[float] = None,
                 *, progress: Any = None) -> Result:
        """The clearance or preload of the stiffest design under ``[design_limits]``
        (Clarabel), nominal or tolerance-robust (``robust``, its quantile and draws)."""
        return self._cmd(["optimise", *self._flags(no_verify=not verify, robust=robust,
                                                    quantile=quantile, samples=samples,
                                                    target_stiffness=target_stiffness)], progress)

    def robust(self, samples: int = 200, out: Optional[str] = None, *, progress: Any = None) -> Result:
        """Monte Carlo of the design metrics over ``samples`` machining-error draws; ``out``
        writes one CSV row per draw."""
        return self._cmd(["robust", *self._flags(samples=samples, out=out)], progress)

    def report(self, out: str = "reports", cache: bool = True, frf_branches: bool = False,
               *, progress: Any = None) -> Result:
        """The design-review report (SVG figures, CSV, index.html) written to ``out``; the
        result is its ``summary.json``."""
        return self._cmd(["report", *self._flags(out=out, no_cache=not cache, quiet=True,
                                                  frf_branches=frf_branches)], progress)

    def __repr__(self) -> str:
        keys = [line.split("=")[0].strip() for line in self._toml.splitlines() if "=" in line]
        return f"Screw({', '.join(keys) or 'the embedded default'})"
