"""A resident model takes 1,000 updates in a row without growing in memory, and each update leaves
the vertices outside its ROI bit-identical."""

import os

import numpy as np

import lode


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def segment_distance(points, line):
    """Distance from each point to the polyline `line`."""
    a, b = line[:-1], line[1:]
    ab = b - a
    t = np.clip(np.einsum("pij,ij->pi", points[:, None, :] - a[None], ab) / np.einsum("ij,ij->i", ab, ab), 0, 1)
    closest = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(points[:, None, :] - closest, axis=2).min(axis=1)


def max_edge(mesh):
    v, f = mesh.vertices, mesh.faces.astype(np.int64)
    return max(np.linalg.norm(v[f[:, i]] - v[f[:, (i + 1) % 3]], axis=1).max() for i in range(3))


def test_thousand_updates_without_memory_growth_and_roi_locality(tiny):
    model = lode.Model(lode.read_mesh(tiny / "lens.ply"))
    line = lode.read_polylines(tiny / "lines.csv")[4]
    # Two short edits of the same part of the lens, 1 m apart, taken in turn: every update moves
    # the surface there. Once the local remesh has refined the part (about 100 updates) the mesh
    # stops growing, so what is measured after that is the model's own memory.
    edits = [[line[90:110:4]], [line[90:110:4] + [0.0, 0.0, -1.0]]]
    rings = 2
    rss = {}
    sizes = []
    refused = flawed = 0
    for i in range(1000):
        if i == 100:
            rss["warm"] = rss_bytes()
            warm_vertices = model.mesh.num_vertices
        mesh = model.mesh
        before = np.column_stack([mesh.x, mesh.y, mesh.z]).view(np.uint64).copy()
        reach = (rings + 1) * max_edge(mesh)
        edit = edits[i % 2]
        try:
            report = model.update(edit, rings=rings, threads=1)
        except lode.ConstraintError:
            # Refused: the model must be as it was.
            refused += 1
            assert np.array_equal(np.column_stack([mesh.x, mesh.y, mesh.z]).view(np.uint64), before), i
            continue
        assert report["snap_ratio"] == 1.0, i
        flawed += not report["output_valid"]["valid"]
        after = np.column_stack([mesh.x, mesh.y, mesh.z]).view(np.uint64)[: len(before)]
        changed = np.flatnonzero((after != before).any(axis=1))
        # Only ROI vertices move, and they lie within the ROI's rings of the edit.
        assert len(changed) <= report["roi_vertices"], i
        if len(changed):
            positions = before[changed].view(np.float64)
            assert segment_distance(positions, edit[0]).max() <= reach, i
        sizes.append(mesh.num_vertices)
    rss["end"] = rss_bytes()
    growth = rss["end"] - rss["warm"]
    print(f"RSS after 100 updates {rss['warm'] / 2**20:.1f} MiB, after 1000 {rss['end'] / 2**20:.1f} MiB "
          f"(+{growth / 2**10:.0f} KiB); mesh {warm_vertices} -> {sizes[-1]} vertices; {refused} refused, "
          f"{flawed} with defects in the ROI")
    # A resident model never keeps a result that is not valid: such an update is refused (the
    # model unchanged, checked above). The same part pushed back and forth 1 m used to wear it
    # (each update left its chain's vertices; after 60 updates every push was refused): since
    # an update may collapse away what earlier ones made (LocalRemeshParams::first_removable),
    # the part keeps its density and every push applies.
    assert flawed == 0
    assert refused <= 10, f"{refused} of 1000 updates refused: the part wears"
    assert sizes[-1] == warm_vertices, "the mesh kept growing: the test would measure that, not a leak"
    assert growth < 1 << 20, f"RSS grew by {growth} bytes over 900 updates"
