"""Shared fixtures: the `sinsim` command the Python results are compared with, and small scenarios."""

import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _binary():
    """The `sinsim` command: $SINSIM_BIN, else the newer of the workspace's release and debug builds,
    else the one on PATH."""
    env = os.environ.get("SINSIM_BIN")
    if env:
        return env
    built = [ROOT / "target" / p / "sinsim" for p in ("release", "debug")]
    built = [p for p in built if p.exists()]
    if built:
        return str(max(built, key=lambda p: p.stat().st_mtime))
    return shutil.which("sinsim")


@pytest.fixture(scope="session")
def cli():
    """Runs the `sinsim` command; fails (not skips) when there is none, so that CI cannot pass
    without comparing against it."""
    exe = _binary()
    if exe is None:
        pytest.fail("no sinsim command: build it (cargo build -p sinsim-cli) or set SINSIM_BIN")

    def call(*args, check=True):
        return subprocess.run([exe, *map(str, args)], capture_output=True, text=True, check=check)

    return call


@pytest.fixture(scope="session")
def examples():
    return ROOT / "examples"
