"""A section edit as a geologist makes one, in Python: read a wireframe, cut a section across it,
push the section 10 units out within its plane (resampled every 15), update the wireframe through
the pushed line, and print the report.

    PYTHONPATH=build/release/python python3 python/examples/update_section.py out/example/orebody.ply
"""

import json
import sys

import lode


def main(path):
    mesh = lode.read_mesh(path)
    print(f"{path}: {mesh.num_vertices} vertices, {mesh.num_faces} faces, valid: {lode.check(mesh)['valid']}")
    lines, cut = lode.section(mesh, axis="x", at=0.35, offset=10.0, step=15.0)
    print(f"section: {cut['polylines']} line(s), {cut['points']} points, pushed 10 out")
    updated, report = lode.update(mesh, lines)
    summary = {k: report[k] for k in ("samples", "roi_vertices", "vertices_moved", "max_displacement_m",
                                      "snap_ratio", "max_snap_gap_m", "volume_before_m3", "volume_after_m3")}
    summary["valid"] = report["output_valid"]["valid"]
    summary["total_s"] = report["timings_s"]["total"]
    print(json.dumps(summary, indent=2))
    if len(sys.argv) > 2:
        lode.write_mesh(updated, sys.argv[2])
        print(f"wrote {sys.argv[2]}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: update_section.py MESH [OUT]")
    main(sys.argv[1])
