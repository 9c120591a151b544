"""Shared fixtures of the Python package's tests: the lode binary of the same build (to compare
bytes with the command), small generated orebodies at mine coordinates, and report helpers."""

import json
import os
import pathlib
import subprocess

import pytest

import lode

SOURCE_DIR = pathlib.Path(os.environ.get("LODE_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="session")
def lode_binary():
    path = os.environ.get("LODE_BINARY")
    if not path or not os.path.exists(path):
        pytest.fail("LODE_BINARY must name the lode binary of this build (ctest sets it)")
    return path


def run_cli(binary, *args, expect=None):
    """Runs `lode ARGS --quiet`; returns (exit code, stderr)."""
    r = subprocess.run([binary, *map(str, args), "--quiet"], capture_output=True, text=True)
    if expect is not None:
        assert r.returncode == expect, r.stderr
    return r.returncode, r.stderr


@pytest.fixture(scope="session")
def lens(tmp_path_factory, lode_binary):
    """A generated lens of about 2,000 triangles (seed 1) with its control lines 5 m outside."""
    d = tmp_path_factory.mktemp("lens")
    run_cli(lode_binary, "generate", "--triangles", 2000, "--seed", 1, "--offset", 5,
            "--out", d / "lens.ply", "--lines-out", d / "lines.csv", expect=0)
    return d


@pytest.fixture(scope="session")
def tiny(tmp_path_factory, lode_binary):
    """A lens of about 500 triangles and its lines 2 m outside: small enough for 1,000 updates."""
    d = tmp_path_factory.mktemp("tiny")
    run_cli(lode_binary, "generate", "--triangles", 500, "--seed", 1, "--offset", 2,
            "--out", d / "lens.ply", "--lines-out", d / "lines.csv", expect=0)
    return d


TIMING_KEYS = {"timings_s", "deform_s"}


def without_timings(report):
    """A report without its timings (the one part that differs between runs)."""
    if isinstance(report, dict):
        return {k: without_timings(v) for k, v in report.items() if k not in TIMING_KEYS}
    if isinstance(report, list):
        return [without_timings(v) for v in report]
    return report


def cli_report(path, drop=("command", "mesh", "lines", "out", "points", "boundary", "lock_lines", "units")):
    """The report `lode COMMAND --report` wrote, without its own fields (command, paths, and the
    units the command was given or read from the file: the Python calls take bare arrays)."""
    with open(path) as f:
        j = json.load(f)
    # Report fields named like a path option ("points", "lines") hold counts: only strings are paths.
    return without_timings({k: v for k, v in j.items() if not (k in drop and isinstance(v, str))})


def same_bytes(a, b):
    return pathlib.Path(a).read_bytes() == pathlib.Path(b).read_bytes()
