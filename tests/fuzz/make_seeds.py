#!/usr/bin/env python3
"""Writes the seed corpora tests/fuzz/corpus/<harness>/ (run from anywhere; rewrites them whole).

Only inputs written for Lode are seeds here: the small files of tests/data/malformed/ and the
generated ones below. The real samples of ../shared/data/real belong to other projects and are
never copied into the project: scripts/fuzz.sh passes that folder as a second, read-only seed
directory, and tests/fuzz_regression_test.cpp replays them from there. The binary seeds of
preprocess, check and update follow the layouts described in tests/fuzz/fuzz_targets.hpp.
"""
import gzip
import io
import json
import math
import pathlib
import shutil
import struct
import zipfile
import zlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
MAL = DATA / "malformed"
OUT = ROOT / "tests" / "fuzz" / "corpus"


def put(harness, name, data):
    d = OUT / harness
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data)


# ---- OMF, Parquet and VTK seeds: small files built here from the formats' specifications ----

def _varint(v):
    out = bytearray()
    while v >= 0x80:
        out.append((v & 0x7F) | 0x80)
        v >>= 7
    out.append(v)
    return bytes(out)


def _zz(v):
    return _varint((v << 1) ^ (v >> 63))


class _Thrift:
    """Thrift compact protocol writer: fields in increasing id order within each struct."""

    def __init__(self):
        self.out, self.last = bytearray(), [0]

    def field(self, fid, t):
        d = fid - self.last[-1]
        self.out += bytes([(d << 4) | t]) if 0 < d <= 15 else bytes([t]) + _zz(fid)
        self.last[-1] = fid

    def i32(self, fid, v):
        self.field(fid, 5)
        self.out += _zz(v)

    def i64(self, fid, v):
        self.field(fid, 6)
        self.out += _zz(v)

    def string(self, fid, v):
        self.field(fid, 8)
        self.out += _varint(len(v)) + v

    def begin(self, fid=None):
        if fid is not None:
            self.field(fid, 12)
        self.last.append(0)

    def end(self):
        self.out.append(0)
        self.last.pop()

    def list_header(self, fid, t, n):
        self.field(fid, 9)
        self.out.append((n << 4) | t if n < 15 else 0xF0 | t)
        if n >= 15:
            self.out += _varint(n)


def parquet(names, columns, double, gzip_pages=False):
    """One row group, one PLAIN data page per required column (DOUBLE or unsigned INT32)."""
    rows = len(columns[0])
    body, offsets = bytearray(b"PAR1"), []
    for col in columns:
        plain = struct.pack("<%d%s" % (rows, "d" if double else "I"), *col)
        stored = gzip.compress(plain, mtime=0) if gzip_pages else plain
        h = _Thrift()
        h.i32(1, 0)
        h.i32(2, len(plain))
        h.i32(3, len(stored))
        h.begin(5)
        h.i32(1, rows)
        h.i32(2, 0)
        h.i32(3, 3)
        h.i32(4, 3)
        h.end()
        h.out.append(0)
        offsets.append((len(body), len(h.out) + len(stored)))
        body += h.out + stored
    m = _Thrift()
    m.i32(1, 1)
    m.list_header(2, 12, len(names) + 1)
    m.begin()
    m.string(4, b"schema")
    m.i32(5, len(names))
    m.end()
    for n in names:
        m.begin()
        m.i32(1, 5 if double else 1)
        m.i32(3, 0)
        m.string(4, n.encode())
        if not double:
            m.i32(6, 13)
        m.end()
    m.i64(3, rows)
    m.list_header(4, 12, 1)
    m.begin()
    m.list_header(1, 12, len(names))
    for n, (off, size) in zip(names, offsets):
        m.begin()
        m.i64(2, off)
        m.begin(3)
        m.i32(1, 5 if double else 1)
        m.list_header(2, 5, 1)
        m.out += _zz(0)
        m.list_header(3, 8, 1)
        m.out += _varint(len(n)) + n.encode()
        m.i32(4, 2 if gzip_pages else 0)
        m.i64(5, rows)
        m.i64(6, size)
        m.i64(7, size)
        m.i64(9, off)
        m.end()
        m.end()
    m.i64(3, rows)
    m.end()
    m.out.append(0)
    return bytes(body + m.out + struct.pack("<I", len(m.out)) + b"PAR1")


def omf2(elements, arrays, comment=b"Open Mining Format 2.0"):
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_STORED) as z:
        for name, data in arrays:
            z.writestr(zipfile.ZipInfo(name, (1980, 1, 1, 0, 0, 0)), data)
        index = json.dumps({"name": "seed", "elements": elements}).encode()
        z.writestr(zipfile.ZipInfo("index.json.gz", (1980, 1, 1, 0, 0, 0)), gzip.compress(index, mtime=0))
        z.comment = comment
    return buf.getvalue()


def omf1(objects, project_uuid, arrays):
    """OMF 1: header, zlib arrays, JSON. `arrays` maps a UUID to raw bytes; the JSON gets their spans."""
    blob, spans = bytearray(), {}
    for uid, raw in arrays.items():
        z = zlib.compress(raw)
        spans[uid] = (60 + len(blob), len(z))
        blob += z
    for uid, (start, length) in spans.items():
        objects[uid]["array"]["start"], objects[uid]["array"]["length"] = start, length
    head = b"\x84\x83\x82\x81" + b"OMF-v0.9.0".ljust(32, b"\0") + bytes.fromhex(project_uuid.replace("-", ""))
    return head + struct.pack("<Q", 60 + len(blob)) + bytes(blob) + json.dumps(objects).encode()


def omf_vtk_seeds():
    vx, vy, vz = [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]
    tri = [(0, 2, 1), (0, 1, 3), (1, 2, 3), (2, 0, 3)]
    verts = parquet(["x", "y", "z"], [vx, vy, vz], True)
    tris = parquet(["a", "b", "c"], [list(c) for c in zip(*tri)], False)
    segs = parquet(["a", "b"], [[0, 1, 2], [1, 2, 0]], False)
    ref = lambda f, n: {"filename": f, "item_count": n}
    put("omf", "tet.omf", omf2([{"name": "tet", "geometry": {"type": "Surface", "origin": [500000, 7000000, 0],
                                                             "vertices": ref("1.parquet", 4), "triangles": ref("2.parquet", 4)}},
                                {"name": "loop", "geometry": {"type": "LineSet", "vertices": ref("1.parquet", 4),
                                                              "segments": ref("3.parquet", 3)}},
                                {"name": "pts", "geometry": {"type": "PointSet", "vertices": ref("1.parquet", 4)}},
                                {"name": "bm", "geometry": {"type": "BlockModel"}}],
                               [("1.parquet", verts), ("2.parquet", tris), ("3.parquet", segs)]))
    gz = parquet(["x", "y", "z"], [vx, vy, vz], True, gzip_pages=True)
    put("omf", "tet_gzip.omf", omf2([{"name": "tet", "geometry": {"type": "Surface", "vertices": ref("1.parquet", 4),
                                                                  "triangles": ref("2.parquet", 4)}}],
                                    [("1.parquet", gz), ("2.parquet", tris)]))
    put("parquet", "vertices.parquet", verts)
    put("parquet", "vertices_gzip.parquet", gz)
    put("parquet", "triangles.parquet", tris)
    pid, eid, gid, vid, tid = ("%08x-0000-4000-8000-%012x" % (k, k) for k in range(1, 6))
    objs = {pid: {"__class__": "Project", "name": "seed", "units": "m", "origin": [0, 0, 0], "elements": [eid]},
            eid: {"__class__": "SurfaceElement", "name": "tet", "geometry": gid, "data": []},
            gid: {"__class__": "SurfaceGeometry", "origin": [1, 2, 3], "vertices": vid, "triangles": tid},
            vid: {"__class__": "Vector3Array", "array": {"dtype": "<f8"}},
            tid: {"__class__": "Int3Array", "array": {"dtype": "<i8"}}}
    raw_v = b"".join(struct.pack("<ddd", *p) for p in zip(vx, vy, vz))
    raw_t = b"".join(struct.pack("<qqq", *t) for t in tri)
    one = omf1(objs, pid, {vid: raw_v, tid: raw_t})
    put("omf", "tet_v1.omf", one)
    put("omf1", "tet_v1.omf", one)
    put("vtp", "tet_ascii.vtp", b'<?xml version="1.0"?>\n<VTKFile type="PolyData" byte_order="LittleEndian">\n'
        b'<PolyData><Piece NumberOfPoints="4" NumberOfPolys="4" NumberOfLines="1">\n'
        b'<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 0 1 0 0 0 1</DataArray></Points>\n'
        b'<Lines><DataArray type="Int32" Name="connectivity" format="ascii">0 1 2 0</DataArray>\n'
        b'<DataArray type="Int32" Name="offsets" format="ascii">4</DataArray></Lines>\n'
        b'<Polys><DataArray type="Int64" Name="connectivity" format="ascii">0 2 1 0 1 3 1 2 3 2 0 3</DataArray>\n'
        b'<DataArray type="Int64" Name="offsets" format="ascii">3 6 9 12</DataArray></Polys>\n'
        b'</Piece></PolyData></VTKFile>\n')
    pts = struct.pack("<12d", 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1)
    conn = struct.pack("<12q", 0, 2, 1, 0, 1, 3, 1, 2, 3, 2, 0, 3)
    offs = struct.pack("<4q", 3, 6, 9, 12)
    blocks = b"".join(struct.pack("<Q", len(x)) + x for x in (pts, conn, offs))
    put("vtp", "tet_raw.vtp", b'<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">\n'
        b'<PolyData><Piece NumberOfPoints="4" NumberOfPolys="4">\n'
        b'<Points><DataArray type="Float64" NumberOfComponents="3" format="appended" offset="0"/></Points>\n'
        b'<Polys><DataArray type="Int64" Name="connectivity" format="appended" offset="104"/>\n'
        b'<DataArray type="Int64" Name="offsets" format="appended" offset="208"/></Polys>\n'
        b'</Piece></PolyData>\n<AppendedData encoding="raw">_' + blocks + b'</AppendedData></VTKFile>\n')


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

    omf_vtk_seeds()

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
