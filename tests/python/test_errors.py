"""Bad input raises lode's exceptions with the message the `lode` command prints after
"error: "; nothing crashes the interpreter."""

import numpy as np
import pytest

import lode
from conftest import SOURCE_DIR, run_cli

MALFORMED = SOURCE_DIR / "tests" / "data" / "malformed"


def manifest():
    rows = []
    for line in (MALFORMED / "MANIFEST.tsv").read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        name, reader = line.split("\t")[:2]
        if reader in ("mesh", "polylines"):
            rows.append((name, reader))
    return rows


@pytest.mark.parametrize("name,reader", manifest())
def test_malformed_files_raise_the_commands_message(name, reader, lens, tmp_path, lode_binary):
    path = MALFORMED / name
    with pytest.raises(lode.Error) as e:
        if reader == "mesh":
            lode.read_mesh(path)
        else:
            lode.read_polylines(path)
    assert type(e.value) in (lode.InvalidInput, lode.IoError)
    if reader == "mesh":
        code, err = run_cli(lode_binary, "check", "--mesh", path)
        command = "check"
    else:
        code, err = run_cli(lode_binary, "update", "--mesh", lens / "lens.ply", "--lines", path,
                            "--out", tmp_path / "o.ply")
        command = "update"
    assert code == 2
    assert err == f"lode {command}: error: {e.value}\n"


def test_missing_file_is_an_io_error(tmp_path, lode_binary):
    with pytest.raises(lode.IoError) as e:
        lode.read_mesh(tmp_path / "none.ply")
    assert run_cli(lode_binary, "check", "--mesh", tmp_path / "none.ply")[1] == f"lode check: error: {e.value}\n"
    with pytest.raises(lode.IoError):
        lode.write_mesh(lode.Mesh(), tmp_path / "no" / "such" / "dir.ply")


def test_unknown_extension(tmp_path, lens):
    with pytest.raises(lode.InvalidInput, match="xyz"):
        lode.write_mesh(lode.read_mesh(lens / "lens.ply"), tmp_path / "x.xyz")


def far_line(lines):
    """The first control line moved 10 km away: no point of it matches the mesh."""
    return [lines[0] + [0, 0, 10000.0]]


def test_unmatched_line_is_a_constraint_error_with_the_commands_message(lens, tmp_path, lode_binary):
    far = far_line(lode.read_polylines(lens / "lines.csv"))
    lode.write_polylines(far, tmp_path / "far.csv")
    mesh = lode.read_mesh(lens / "lens.ply")
    with pytest.raises(lode.Error) as e:
        lode.update(mesh, far, max_distance=100)
    code, err = run_cli(lode_binary, "update", "--mesh", lens / "lens.ply", "--lines", tmp_path / "far.csv",
                        "--max-distance", 100, "--out", tmp_path / "o.ply")
    assert err == f"lode update: error: {e.value}\n"
    assert (type(e.value), code) in ((lode.ConstraintError, 1), (lode.InvalidInput, 2))


def test_a_failed_update_leaves_the_model_unchanged(lens):
    model = lode.Model(lode.read_mesh(lens / "lens.ply"))
    before = model.mesh.copy()
    with pytest.raises(lode.Error):
        model.update(far_line(lode.read_polylines(lens / "lines.csv")), max_distance=100)
    assert model.mesh == before
    assert model.update(lode.read_polylines(lens / "lines.csv"))["snap_ratio"] == 1.0


def test_bad_parameters_name_what(lens):
    mesh = lode.read_mesh(lens / "lens.ply")
    lines = lode.read_polylines(lens / "lines.csv")
    with pytest.raises(lode.InvalidInput, match="unknown keyword 'ringz'"):
        lode.update(mesh, lines, ringz=3)
    with pytest.raises(lode.InvalidInput, match="energy: expected 'laplacian' or 'bilaplacian', got 'x'"):
        lode.update(mesh, lines, energy="x")
    with pytest.raises(lode.InvalidInput, match="rings: expected an integer"):
        lode.update(mesh, lines, rings="eight")
    with pytest.raises(lode.InvalidInput, match="threads: must be 0 or more"):
        lode.check(mesh, threads=-1)
    with pytest.raises(lode.InvalidInput, match=r"lines\[1\]: expected shape \(n, 3\)"):
        lode.update(mesh, [lines[0], np.zeros((4, 2))])
    with pytest.raises(lode.InvalidInput, match="only lode.update takes it"):
        lode.Model(mesh).update(lines, simplify=0.5)
    with pytest.raises(lode.InvalidInput, match="give ratio or faces"):
        lode.simplify(mesh)
    with pytest.raises(lode.InvalidInput, match="give axis"):
        lode.section(mesh)
    with pytest.raises(lode.InvalidInput, match="give points or lines"):
        lode.model(cell=1.0)


def test_cancel_flag_raises_cancelled(lens):
    flag = lode.CancelFlag()
    flag.set()
    with pytest.raises(lode.Cancelled):
        lode.update(lode.read_mesh(lens / "lens.ply"), lode.read_polylines(lens / "lines.csv"), cancel=flag)
    with pytest.raises(lode.Cancelled):
        lode.check(lode.read_mesh(lens / "lens.ply"), cancel=flag)
    flag.clear()
    assert lode.check(lode.read_mesh(lens / "lens.ply"), cancel=flag)["valid"]


def test_views_of_a_model_block_its_update(lens):
    model = lode.Model(lode.read_mesh(lens / "lens.ply"))
    lines = lode.read_polylines(lens / "lines.csv")
    faces = model.mesh.faces
    with pytest.raises(lode.Error, match="1 numpy array"):
        model.update(lines)
    del faces
    model.update(lines)
    snapshot = model.mesh.copy()  # a copy does not block, and does not follow later updates
    model.update(lines)
    assert snapshot != model.mesh
