"""Shared helpers of the package's tests: the command-line tool they compare against."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def binary() -> pathlib.Path:
    """The command-line tool of the same tree (ROLLERSCREW_BIN, else target/release)."""
    p = pathlib.Path(os.environ.get("ROLLERSCREW_BIN", ROOT / "target" / "release" / "rollerscrew"))
    if not p.is_file():
        pytest.fail(f"the command-line tool {p} is not built (cargo build --release)")
    return p


def cli(args, config_text=None, tmp_path=None, env=None):
    """Runs the tool with ``--json`` (and ``--config`` of ``config_text``); returns
    (exit status, stdout without its final newline, stderr)."""
    argv = [str(binary()), *args, "--json"]
    if config_text is not None:
        cfg = tmp_path / "screw.toml"
        cfg.write_text(config_text, encoding="utf-8")
        argv += ["--config", str(cfg)]
    e = dict(os.environ)
    e.update(env or {})
    o = subprocess.run(argv, capture_output=True, text=True, env=e, cwd=tmp_path or ROOT)
    out = o.stdout[:-1] if o.stdout.endswith("\n") else o.stdout
    return o.returncode, out, o.stderr
