"""The Python readers on the real OMF files (../shared/data/real/omf, read where they are): element=
picks a surface, line set or point set, what a read skips comes as lode.ReadWarning, and the
arrays are the command's (lode convert to OBJ/CSV read back)."""

import warnings

import numpy as np
import pytest

import lode

from conftest import SOURCE_DIR, run_cli

OMF = SOURCE_DIR.parent / "shared" / "data" / "real" / "omf"


def read_quietly(read, *args, **kwargs):
    """The result and the ReadWarning messages of one read."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        value = read(*args, **kwargs)
    return value, [str(w.message) for w in caught if issubclass(w.category, lode.ReadWarning)]


def test_bunny_is_the_obj():
    omf, messages = read_quietly(lode.read_mesh, OMF / "bunny.omf")
    obj = lode.read_mesh(OMF / "bunny.obj")
    assert omf.num_vertices == 69634 and omf.num_faces == 69630
    assert np.array_equal(omf.faces, obj.faces)
    # The OBJ prints its coordinates with 6 significant digits.
    assert np.allclose(omf.vertices, obj.vertices, rtol=1e-5, atol=0)
    assert messages == []


def test_pyramid_surface_and_outline():
    surface, messages = read_quietly(lode.read_mesh, OMF / "pyramid.omf")
    assert surface.num_faces == 6 and lode.check(surface)["valid"]
    assert any("Pyramid outline" in m for m in messages)  # the line set not read as a mesh
    outline, messages = read_quietly(lode.read_polylines, OMF / "pyramid.omf", element="Pyramid outline")
    assert len(outline) >= 1 and all(a.shape[1] == 3 for a in outline)
    assert any("Pyramid surface" in m for m in messages)


def test_one_of_everything_needs_its_element_and_warns_of_the_rest():
    path = OMF / "one_of_everything.omf"
    with pytest.raises(lode.InvalidInput, match="3 surfaces"):
        lode.read_mesh(path)
    with pytest.raises(lode.InvalidInput, match="no surface named 'Nope'"):
        lode.read_mesh(path, element="Nope")
    mesh, messages = read_quietly(lode.read_mesh, path, element="Pyramid surface")
    assert mesh.num_faces > 0
    skipped = [m for m in messages if "skipped" in m]
    for kind in ("GridSurface", "BlockModel"):
        assert any(kind in m for m in skipped), (kind, skipped)
    # The second surface by number is the Composite's cube.
    cube, _ = read_quietly(lode.read_mesh, path, element="#2")
    assert cube.num_faces == 12
    lines, _ = read_quietly(lode.read_polylines, path, element="Pyramid lines")
    points, _ = read_quietly(lode.read_points, path, element="Pyramid points")
    assert len(lines) > 0 and points.shape[0] > 0 and points.shape[1] == 3
    with pytest.raises(lode.InvalidInput, match="no point set named 'Nope'"):
        lode.read_points(path, element="Nope")


def test_warnings_can_be_errors():
    with warnings.catch_warnings():
        warnings.simplefilter("error", lode.ReadWarning)
        with pytest.raises(lode.ReadWarning):
            lode.read_mesh(OMF / "one_of_everything.omf", element="Pyramid surface")


@pytest.mark.parametrize("name, element", [("plane_surface.omf", None), ("test_proj.omf", "#1"), ("test_proj.omf", "#2")])
def test_omf1_files_read_as_the_command_reads_them(tmp_path, lode_binary, name, element):
    args = ["--element", element] if element else []
    run_cli(lode_binary, "convert", OMF / name, tmp_path / "m.obj", *args, expect=0)
    mesh, _ = read_quietly(lode.read_mesh, OMF / name, element=element)
    assert mesh == lode.read_mesh(tmp_path / "m.obj")  # OBJ prints the shortest exact decimals
    assert mesh.num_faces > 0


def test_every_real_omf_reads_with_its_warnings():
    for path in sorted(OMF.glob("*.omf")):
        try:
            mesh, messages = read_quietly(lode.read_mesh, path)
        except lode.InvalidInput as e:  # several surfaces: the message lists them
            assert "surfaces" in str(e), path
            mesh, messages = read_quietly(lode.read_mesh, path, element="#1")
        assert mesh.num_faces > 0, path
        assert all(isinstance(m, str) and str(path) in m for m in messages), path
