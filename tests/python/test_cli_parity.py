"""Every call on the same input gives the same bytes as the `lode` command, and the same report
(but for timings and the command's own fields: its name and the file paths)."""

import os
import pathlib

import pytest

import lode
from conftest import SOURCE_DIR, cli_report, run_cli, same_bytes, without_timings

REAL = SOURCE_DIR.parent / "shared" / "data" / "real"


def check_same(py_mesh, py_report, cli_out, cli_report_path, tmp_path):
    lode.write_mesh(py_mesh, tmp_path / ("py" + pathlib.Path(cli_out).suffix))
    assert same_bytes(tmp_path / ("py" + pathlib.Path(cli_out).suffix), cli_out)
    assert without_timings(py_report) == cli_report(cli_report_path)


def test_check(lens, tmp_path, lode_binary):
    run_cli(lode_binary, "check", "--mesh", lens / "lens.ply", "--report", tmp_path / "r.json", expect=0)
    assert without_timings(lode.check(lode.read_mesh(lens / "lens.ply"))) == cli_report(tmp_path / "r.json")


def test_update(lens, tmp_path, lode_binary):
    run_cli(lode_binary, "update", "--mesh", lens / "lens.ply", "--lines", lens / "lines.csv",
            "--out", tmp_path / "cli.ply", "--report", tmp_path / "r.json", "--rings", 6, expect=0)
    m, rep = lode.update(lode.read_mesh(lens / "lens.ply"), lode.read_polylines(lens / "lines.csv"), rings=6)
    check_same(m, rep, tmp_path / "cli.ply", tmp_path / "r.json", tmp_path)
    assert rep["snap_ratio"] == 1.0 and rep["output_valid"]["valid"]


def test_update_simplified(lens, tmp_path, lode_binary):
    run_cli(lode_binary, "update", "--mesh", lens / "lens.ply", "--lines", lens / "lines.csv", "--simplify", 0.5,
            "--energy", "bilaplacian", "--out", tmp_path / "cli.obj", "--report", tmp_path / "r.json", expect=0)
    m, rep = lode.update(lode.read_mesh(lens / "lens.ply"), lode.read_polylines(lens / "lines.csv"),
                         simplify=0.5, energy="bilaplacian")
    check_same(m, rep, tmp_path / "cli.obj", tmp_path / "r.json", tmp_path)


def test_resident_model_matches_the_command(lens, tmp_path, lode_binary):
    run_cli(lode_binary, "update", "--mesh", lens / "lens.ply", "--lines", lens / "lines.csv",
            "--out", tmp_path / "cli.ply", "--report", tmp_path / "r.json", expect=0)
    model = lode.Model(lode.read_mesh(lens / "lens.ply"))
    rep = model.update(lode.read_polylines(lens / "lines.csv"))
    check_same(model.mesh, rep, tmp_path / "cli.ply", tmp_path / "r.json", tmp_path)
    assert without_timings(model.check()) == without_timings(lode.check(model.mesh.copy()))


def test_snap(lens, tmp_path, lode_binary):
    run_cli(lode_binary, "snap", "--mesh", lens / "lens.ply", "--lines", lens / "lines.csv",
            "--out", tmp_path / "cli.ply", "--report", tmp_path / "r.json")
    m, rep = lode.snap(lode.read_mesh(lens / "lens.ply"), lines=lode.read_polylines(lens / "lines.csv"))
    check_same(m, rep, tmp_path / "cli.ply", tmp_path / "r.json", tmp_path)


@pytest.fixture(scope="module")
def boundary(lens, tmp_path_factory, lode_binary):
    """A section loop across the lens (a boundary lying on the surface)."""
    path = tmp_path_factory.mktemp("boundary") / "b.csv"
    run_cli(lode_binary, "section", "--mesh", lens / "lens.ply", "--axis", "x", "--at", 0.4, "--out", path, expect=0)
    return path


def test_clip(lens, boundary, tmp_path, lode_binary):
    run_cli(lode_binary, "clip", "--mesh", lens / "lens.ply", "--boundary", boundary,
            "--out", tmp_path / "cli.ply", "--report", tmp_path / "r.json", expect=0)
    m, rep = lode.clip(lode.read_mesh(lens / "lens.ply"), lode.read_polylines(boundary))
    check_same(m, rep, tmp_path / "cli.ply", tmp_path / "r.json", tmp_path)
    assert rep["faces_clipped"] > 0


def test_section(lens, tmp_path, lode_binary):
    run_cli(lode_binary, "section", "--mesh", lens / "lens.ply", "--axis", "y", "--at", 0.35, "--offset", 10,
            "--step", 15, "--out", tmp_path / "cli.csv", "--report", tmp_path / "r.json", expect=0)
    lines, rep = lode.section(lode.read_mesh(lens / "lens.ply"), axis="y", at=0.35, offset=10, step=15)
    lode.write_polylines(lines, tmp_path / "py.csv")
    assert same_bytes(tmp_path / "py.csv", tmp_path / "cli.csv")
    assert without_timings(rep) == cli_report(tmp_path / "r.json")


def test_reconstruct(lens, tmp_path, lode_binary):
    run_cli(lode_binary, "reconstruct", "--mesh", lens / "lens.ply", "--edge", 60,
            "--out", tmp_path / "cli.ply", "--report", tmp_path / "r.json")
    m, rep = lode.reconstruct(lode.read_mesh(lens / "lens.ply"), 60)
    check_same(m, rep, tmp_path / "cli.ply", tmp_path / "r.json", tmp_path)


def test_simplify(lens, tmp_path, lode_binary):
    run_cli(lode_binary, "simplify", "--mesh", lens / "lens.ply", "--ratio", 0.5, "--lock-lines", lens / "lines.csv",
            "--lock-distance", 20, "--out", tmp_path / "cli.ply", "--report", tmp_path / "r.json")
    m, rep = lode.simplify(lode.read_mesh(lens / "lens.ply"), ratio=0.5,
                           lock_lines=lode.read_polylines(lens / "lines.csv"), lock_distance=20)
    check_same(m, rep, tmp_path / "cli.ply", tmp_path / "r.json", tmp_path)
    run_cli(lode_binary, "simplify", "--mesh", lens / "lens.ply", "--faces", 900,
            "--out", tmp_path / "cli2.ply", "--report", tmp_path / "r2.json")
    m, rep = lode.simplify(lode.read_mesh(lens / "lens.ply"), faces=900)
    check_same(m, rep, tmp_path / "cli2.ply", tmp_path / "r2.json", tmp_path)


def test_repair(lens, tmp_path, lode_binary):
    src = REAL / "babbitt" / "Mpz.stl"
    if not src.exists():
        src = lens / "lens.ply"
    run_cli(lode_binary, "repair", "--mesh", src, "--out", tmp_path / "cli.ply", "--report", tmp_path / "r.json")
    m, rep = lode.repair(lode.read_mesh(src))
    check_same(m, rep, tmp_path / "cli.ply", tmp_path / "r.json", tmp_path)


def test_model(lens, tmp_path, lode_binary):
    # Section loops of the lens every 150 m, interpolated again.
    run_cli(lode_binary, "section", "--mesh", lens / "lens.ply", "--axis", "x", "--at", 0.1, "--spacing", 150,
            "--out", tmp_path / "loops.csv", expect=0)
    run_cli(lode_binary, "model", "--lines", tmp_path / "loops.csv", "--cell", 40,
            "--out", tmp_path / "cli.ply", "--report", tmp_path / "r.json")
    m, rep = lode.model(lines=lode.read_polylines(tmp_path / "loops.csv"), cell=40)
    check_same(m, rep, tmp_path / "cli.ply", tmp_path / "r.json", tmp_path)
    assert rep["output"]["faces"] > 0


def test_the_example_runs(lens, tmp_path):
    import subprocess
    import sys
    r = subprocess.run([sys.executable, str(SOURCE_DIR / "python" / "examples" / "update_section.py"),
                        str(lens / "lens.ply"), str(tmp_path / "out.ply")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert '"snap_ratio": 1.0' in r.stdout and lode.check(lode.read_mesh(tmp_path / "out.ply"))["valid"]
