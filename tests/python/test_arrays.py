"""numpy -> lode.Mesh -> numpy: bit-exact, views without copies, read-only, inputs converted."""

import numpy as np
import pytest

import lode


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def awkward_vertices(n, rng):
    """Mine coordinates with every awkward bit pattern a float64 position can have."""
    v = np.column_stack([500000 + rng.uniform(-1e3, 1e3, n), 7000000 + rng.uniform(-1e3, 1e3, n),
                         rng.uniform(-500, 500, n)])
    v[0] = [-0.0, 0.0, 5e-324]                    # negative zero, the smallest subnormal
    # The largest magnitude a mesh may hold (the engine refuses coordinates beyond 1e15 model
    # units: its float frames and squared distances would overflow), the smallest normal.
    v[1] = [np.nextafter(500000, 1e9), 1e15, -2.2250738585072014e-308]
    return v


def test_a_coordinate_beyond_what_the_computation_holds_is_refused_naming_the_vertex():
    v = awkward_vertices(10, np.random.default_rng(7))
    v[3, 1] = 1.7976931348623157e308
    with pytest.raises(lode.InvalidInput, match="vertex 3"):
        lode.Mesh(v, np.array([[0, 1, 2]], dtype=np.uint32))


def test_round_trip_is_bit_exact():
    rng = np.random.default_rng(7)
    v = awkward_vertices(1000, rng)
    f = rng.integers(0, 1000, size=(3000, 3)).astype(np.uint32)
    m = lode.Mesh(v, f)
    assert (m.num_vertices, m.num_faces) == (1000, 3000)
    assert np.array_equal(bits(m.vertices), bits(v))
    assert np.array_equal(bits(m.x), bits(v[:, 0])) and np.array_equal(bits(m.z), bits(v[:, 2]))
    assert m.faces.dtype == np.uint32 and np.array_equal(m.faces, f)
    # ... and back again: a Mesh from its own arrays is the same mesh.
    assert lode.Mesh(m.vertices, m.faces) == m


def test_faces_and_axes_are_views_not_copies():
    v = np.arange(30, dtype=np.float64).reshape(10, 3)
    f = np.array([[0, 1, 2], [2, 3, 4]], dtype=np.uint32)
    m = lode.Mesh(v, f)
    # The engine's buffers: two views share memory, and neither shares the input's (converted once).
    assert np.shares_memory(m.faces, m.faces) and np.shares_memory(m.x, m.x)
    assert m.faces.__array_interface__["data"][0] == m.faces.__array_interface__["data"][0]
    assert m.x.__array_interface__["data"][0] == m.x.__array_interface__["data"][0]
    assert not np.shares_memory(m.faces, f) and not np.shares_memory(m.x, v)
    for a in (m.faces, m.x, m.y, m.z, m.vertices):
        assert not a.flags.writeable
        with pytest.raises(ValueError):
            a[0] = 1
    w = m.faces.copy()  # a writable one
    w[0, 0] = 9
    assert m.faces[0, 0] == 0


def test_views_keep_the_mesh_alive():
    m = lode.Mesh(np.ones((3, 3)) * [[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.array([[0, 1, 2]]))
    faces, x = m.faces, m.x
    del m
    assert faces.tolist() == [[0, 1, 2]] and x.tolist() == [0, 1, 0]


@pytest.mark.parametrize("dtype", [np.int8, np.int16, np.int32, np.int64, np.uint16, np.uint32, np.uint64])
def test_any_integer_faces_and_any_layout(dtype):
    v = np.asfortranarray(np.arange(15, dtype=np.float32).reshape(5, 3))  # float32, column-major
    f = np.array([[0, 1, 2], [2, 3, 4]], dtype=dtype)[::-1][::-1]
    m = lode.Mesh(v, f)
    assert np.array_equal(m.vertices, v.astype(np.float64))
    assert np.array_equal(m.faces, f.astype(np.uint32))
    strided = np.arange(60, dtype=np.float64).reshape(10, 6)[::2, ::2]  # not contiguous
    assert np.array_equal(lode.Mesh(strided, f).vertices, strided)


def test_bad_arrays_raise_invalid_input():
    v = np.zeros((4, 3))
    with pytest.raises(lode.InvalidInput, match=r"vertices: expected shape \(n, 3\), got \(4, 2\)"):
        lode.Mesh(np.zeros((4, 2)), [[0, 1, 2]])
    with pytest.raises(lode.InvalidInput, match="faces: expected integer vertex ids"):
        lode.Mesh(v, np.zeros((1, 3)))
    with pytest.raises(lode.InvalidInput, match="face 0 has vertex id -1"):
        lode.Mesh(v, np.array([[0, 1, -1]]))
    with pytest.raises(lode.InvalidInput, match="face 1"):
        lode.Mesh(v, np.array([[0, 1, 2], [0, 1, 4]], dtype=np.uint32))  # the engine's own check
    bad = v.copy()
    bad[2, 1] = np.nan
    with pytest.raises(lode.InvalidInput, match="vertex 2"):
        lode.Mesh(bad, [[0, 1, 2]])
    assert issubclass(lode.InvalidInput, lode.Error) and issubclass(lode.IoError, lode.Error)
    assert issubclass(lode.Cancelled, lode.Error) and issubclass(lode.ConstraintError, lode.Error)


def test_polylines_round_trip_through_files(lens, tmp_path, lode_binary):
    from conftest import run_cli, same_bytes
    lines = lode.read_polylines(lens / "lines.csv")
    assert all(a.dtype == np.float64 and a.shape[1] == 3 for a in lines)
    lode.write_polylines(lines, tmp_path / "py.csv")
    run_cli(lode_binary, "convert", lens / "lines.csv", tmp_path / "cli.csv", expect=0)
    assert same_bytes(tmp_path / "py.csv", tmp_path / "cli.csv")
    again = lode.read_polylines(tmp_path / "py.csv")
    assert len(again) == len(lines) and all(np.array_equal(bits(a), bits(b)) for a, b in zip(again, lines))
    # A loop ends on its first point and comes back a loop.
    loop = [np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 0, 0]], dtype=float)]
    lode.write_polylines(loop, tmp_path / "loop.obj")
    assert np.array_equal(lode.read_polylines(tmp_path / "loop.obj")[0], loop[0])


def test_mesh_files_round_trip_bit_exact(lens, tmp_path, lode_binary):
    from conftest import run_cli, same_bytes
    m = lode.read_mesh(lens / "lens.ply")
    for ext in ("ply", "obj", "off", "stl"):
        lode.write_mesh(m, tmp_path / f"py.{ext}")
        run_cli(lode_binary, "convert", lens / "lens.ply", tmp_path / f"cli.{ext}", expect=0)
        assert same_bytes(tmp_path / f"py.{ext}", tmp_path / f"cli.{ext}"), ext
    assert lode.read_mesh(tmp_path / "py.ply") == m
