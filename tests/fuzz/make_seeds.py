#!/usr/bin/env python3
"""Writes the seed corpora tests/fuzz/corpus/<harness>/ (run from anywhere; rewrites them whole).

Only inputs written for Lode are seeds here: the small files of tests/data/malformed/ and the
generated ones below. The real samples of ../shared/data/real belong to other projects and are
never copied into the project: scripts/fuzz.sh passes that folder as a second, read-only seed
directory, and tests/fuzz_regression_test.cpp replays them from there. The binary seeds of
preprocess, check and update follow the layouts described in tests/fuzz/fuzz_targets.hpp.
"""
import math
import pathlib
import shutil
import struct

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
MAL = DATA / "malformed"
OUT = ROOT / "tests" / "fuzz" / "corpus"


def put(harness, name, data):
    d = OUT / harness
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data)


def main():
    if OUT.exists():
        shutil.rmtree(OUT)
    prefixes = {"obj_": "obj", "ply_": "ply", "stl_": "stl", "off_": "off", "csv_": "csv",
                "gocad_": "gocad", "dxf_": "dxf", "surpac_": "str", "gmt_": "gmt"}
    for f in sorted(MAL.iterdir()):
        for p, h in prefixes.items():
            if f.name.startswith(p):
                put(h, f.name, f.read_bytes())
        if f.name.startswith("dtm_") and f.suffix == ".dtm":
            put("dtm", f.stem, f.read_bytes() + b"\0" + f.with_suffix(".str").read_bytes())
        if f.name.startswith("csv_"):
            put("points", f.name, b"\0" + f.read_bytes())
        if f.name.startswith("obj_"):
            put("points", f.name, b"\1" + f.read_bytes())


    # Small valid text files written here.
    put("obj", "tet.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\nl 1 2 3\nl 4 1\n")
    put("obj", "quads.obj", b"# quad\nv 500000.5 7000000.25 10\nv 500001 7000000 10\nv 500001 7000001 10\n"
        b"v 500000 7000001 10\nvn 0 0 1\nvt 0 0\nf 1/1/1 2/1/1 3/1/1 4/1/1\nf -4 -2 -1\n")
    put("ply", "tet_ascii.ply", b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
        b"property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n"
        b"0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 2 0 3\n")
    verts = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
    faces = [(0, 2, 1), (0, 1, 3), (1, 2, 3), (2, 0, 3)]
    body = b"".join(struct.pack("<ddd", *v) for v in verts) + b"".join(struct.pack("<Biii", 3, *f) for f in faces)
    put("ply", "tet_binary.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty double x\n"
        b"property double y\nproperty double z\nelement face 4\nproperty list uchar int vertex_indices\n"
        b"end_header\n" + body)
    put("stl", "tri_ascii.stl", b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
        b"vertex 0 1 0\nendloop\nendfacet\nendsolid t\n")
    put("off", "tet.off", b"OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 2 0 3\n")
    put("csv", "two_lines.csv", b"id,x,y,z\n1,0,0,0\n1,1,0,0\n1,1,1,0\n1,0,0,0\n2;5;5;5\n2;6;6;6\n")
    put("gmt", "two_segments.gmt", b"# test\n> a\n0 0 0\n1 1 1\n> b\n2 2\n3 3\n")
    put("points", "xyz.csv", b"\0x,y,z\n1,2,3\n4,5,6\n")
    put("points", "normals.csv", b"\0x y z nx ny nz\n1 2 3 0 0 1\n4 5 6 0 1 0\n")
    put("points", "v.obj", b"\1v 1 2 3\nv 4 5 6\n")

    # preprocess: mode, scale, repeat, crossing, simplify, angle, sample; then polylines.
    def lines_i8(pts_lists):
        out = b""
        for closed, pts in pts_lists:
            out += bytes([(len(pts) << 1) | closed])
            for p in pts:
                out += struct.pack("<bbb", *p)
        return out
    square = (1, [(0, 0, 0), (10, 0, 0), (10, 10, 0), (0, 10, 0)])
    diag = (0, [(-5, 5, 0), (5, 5, 0), (15, 5, 0)])
    dup = (0, [(15, 5, 0), (5, 5, 0), (-5, 5, 0)])
    zig = (0, [(0, 0, 1), (1, 1, 1), (2, 0, 1), (3, 1, 1), (4, 0, 1), (4, 0, 1), (5, 1, 1)])
    put("preprocess", "grid_crossing", bytes([0, 0, 0, 0, 1, 42, 4]) + lines_i8([square, diag, dup, zig]))
    put("preprocess", "mine_scaled", bytes([1, 4, 3, 8, 5, 42, 9]) + lines_i8([square, diag, zig]))
    put("preprocess", "no_crossing_search", bytes([0, 0, 0, 255, 0, 0, 0]) + lines_i8([square, dup]))
    raw = bytes([(3 << 1) | 0]) + b"".join(struct.pack("<ddd", *p) for p in
                                            [(500000.1, 7000000.2, 100), (500010.3, 7000000.2, 101), (500010.3, 7000020, 99)])
    put("preprocess", "raw_doubles", bytes([2, 0, 0, 0, 16, 42, 3]) + raw)
    put("preprocess", "csv_text", bytes([3, 0, 0, 0, 16, 42, 3]) + b"1,0,0,0\n1,5,0,0\n1,5,5,0\n2,0,5,0\n2,5,0,0\n")

    # check: mode (bits 0-1 codec, 3 = OFF text; bit 2 no self-intersections; bits 3-7 max_listed).
    def mesh_i8(mode, scale, verts, faces):
        return bytes([mode, scale, len(verts)]) + b"".join(struct.pack("<bbb", *v) for v in verts) + \
            b"".join(bytes(f) for f in faces)
    cube_v = [(x, y, z) for x in (0, 9) for y in (0, 9) for z in (0, 9)]
    cube_f = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1), (2, 3, 7), (2, 7, 6),
              (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    put("check", "cube", mesh_i8(31 << 3, 0, cube_v, cube_f))
    put("check", "cube_mine", mesh_i8((31 << 3) | 1, 6, cube_v, cube_f))
    put("check", "cube_flipped_dup", mesh_i8(2 << 3, 0, cube_v, cube_f[:11] + [(3, 7, 1), (0, 1, 3)]))
    put("check", "tets_crossing", mesh_i8(8 << 3, 0, [(0, 0, 0), (9, 0, 0), (0, 9, 0), (0, 0, 9), (2, 2, -3), (3, 3, 5), (1, 4, 4)],
                                          [(0, 2, 1), (0, 1, 3), (1, 2, 3), (2, 0, 3), (4, 5, 6), (0, 0, 1)]))
    put("check", "tet_off", bytes([(31 << 3) | 3, 0]) +
        b"OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 2 0 3\n")
    put("check", "tet_raw", bytes([(31 << 3) | 2, 0, 4]) + b"".join(struct.pack("<ddd", *v) for v in
        [(500000.5, 7000000.5, 1), (500001.5, 7000000.5, 1), (500000.5, 7000001.5, 1), (500000.5, 7000000.5, 2)]) +
        b"".join(bytes(f) for f in faces))

    # update: opt, rings, sample, crossing, [direction], then up to 4 polylines of signed bytes.
    def upd(opt, rings, sam, cross, lines, direction=None):
        b = bytes([opt, rings, sam, cross])
        if direction:
            b += struct.pack("<bbb", *direction)
        for closed, pts in lines:
            b += bytes([(len(pts) << 1) | closed]) + b"".join(struct.pack("<bbb", *p) for p in pts)
        return b
    loop = (1, [(round(105 * math.cos(t)), 0, round(105 * math.sin(t))) for t in [i * math.pi / 6 for i in range(12)]])
    arc = (0, [(0, round(100 * math.cos(t)), round(105 * math.sin(t))) for t in [0.3 + i * 0.25 for i in range(8)]])
    arc2 = (0, [(round(60 * math.cos(t)), round(60 * math.sin(t)), 99) for t in [i * 0.3 for i in range(6)]])
    put("update", "section_loop", upd(0, 3, 0, 255, [loop]))
    put("update", "two_arcs", upd(2, 4, 2, 255, [arc, arc2]))
    put("update", "bilaplacian_direction", upd(1 | 8, 2, 0, 255, [arc2], direction=(0, 0, -1)))
    put("update", "adaptive_crossing", upd(4, 1, 3, 10, [loop, arc]))


if __name__ == "__main__":
    main()
