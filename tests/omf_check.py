#!/usr/bin/python3
"""Independent check of an OMF 2 file Lode wrote, with Python's own zipfile, gzip and json and a
small Thrift compact-protocol reader written here (not Lode's): the archive comment, every member
stored with a good CRC, index.json.gz, and for every array the Parquet magic, footer, schema,
row count = item_count, codec and encodings, and the PLAIN values of the first data page.

usage: omf_check.py FILE.omf [--dump]   (exit 0 when everything holds; --dump prints the footers)
Run by ctest (omf_python_check) on files omf_test writes, and usable on any OMF 2 file."""
import gzip
import json
import struct
import sys
import zipfile


class Compact:
    """Thrift compact protocol: structs as {field id: value}, lists as Python lists."""

    def __init__(self, data, pos=0):
        self.d, self.p = data, pos

    def byte(self):
        b = self.d[self.p]
        self.p += 1
        return b

    def varint(self):
        shift = v = 0
        while True:
            b = self.byte()
            v |= (b & 0x7F) << shift
            shift += 7
            if not b & 0x80:
                return v

    def zigzag(self):
        v = self.varint()
        return (v >> 1) ^ -(v & 1)

    def value(self, t):
        if t in (1, 2):
            return self.byte() == 1
        if t == 3:
            return struct.unpack("b", bytes([self.byte()]))[0]
        if t in (4, 5, 6):
            return self.zigzag()
        if t == 7:
            self.p += 8
            return struct.unpack("<d", self.d[self.p - 8:self.p])[0]
        if t == 8:
            n = self.varint()
            self.p += n
            return bytes(self.d[self.p - n:self.p])
        if t in (9, 10):
            h = self.byte()
            n = h >> 4
            if n == 15:
                n = self.varint()
            return [self.value(h & 15) for _ in range(n)]
        if t == 12:
            return self.struct()
        raise ValueError("thrift type %d" % t)

    def struct(self):
        out, last = {}, 0
        while True:
            h = self.byte()
            if h == 0:
                return out
            t, delta = h & 15, h >> 4
            fid = last + delta if delta else self.zigzag()
            last = fid
            out[fid] = (t == 1) if t in (1, 2) else self.value(t)


def fail(msg):
    print("omf_check: FAIL: " + msg)
    sys.exit(1)


def check_parquet(name, data, item_count, dump):
    if data[:4] != b"PAR1" or data[-4:] != b"PAR1":
        fail(name + ": no PAR1 magic at both ends")
    (flen,) = struct.unpack("<I", data[-8:-4])
    meta = Compact(data, len(data) - 8 - flen).struct()
    if dump:
        print(name, meta)
    schema, rows, groups = meta[2], meta[3], meta[4]
    if rows != item_count:
        fail("%s: %d rows, index says item_count %d" % (name, rows, item_count))
    leaves = schema[1:]
    if schema[0].get(5) != len(leaves):
        fail(name + ": root num_children differs from the leaves")
    cols = {}
    for leaf in leaves:
        if leaf.get(3, 0) != 0:
            fail(name + ": a column that is not REQUIRED")
        cols[leaf[4].decode()] = leaf
    names = sorted(cols)
    if names not in (["x", "y", "z"], ["a", "b", "c"], ["a", "b"]):
        fail(name + ": unexpected columns %s" % names)
    for n, leaf in cols.items():
        if n in "xyz" and leaf[1] != 5:
            fail(name + ": vertex column %s is not DOUBLE" % n)
        if n in "abc":
            if leaf[1] != 1:
                fail(name + ": index column %s is not INT32" % n)
            logical = leaf.get(10, {}).get(10)
            if not logical or logical.get(1) != 32 or logical.get(2) is not False:
                fail(name + ": index column %s lacks the unsigned 32-bit logical type" % n)
    values = {}
    for g in groups:
        for c, leaf in zip(g[1], leaves):
            m = c[3]
            if m[4] != 0:
                fail(name + ": codec %d, Lode writes UNCOMPRESSED" % m[4])
            if m[5] != rows:
                fail(name + ": column chunk num_values differs from rows")
            r = Compact(data, m[9])
            page = r.struct()
            dph = page[5]
            if page[1] != 0 or dph[2] != 0:
                fail(name + ": first page is not a PLAIN data page")
            body = data[r.p:r.p + page[3]]
            fmt = "<%dd" % dph[1] if leaf[1] == 5 else "<%dI" % dph[1]
            values[leaf[4].decode()] = struct.unpack(fmt, body[:struct.calcsize(fmt)])
    return values


def main():
    path, dump = sys.argv[1], "--dump" in sys.argv
    z = zipfile.ZipFile(path)
    if not z.comment.startswith(b"Open Mining Format 2.0"):
        fail("archive comment %r does not name OMF 2.0" % z.comment)
    bad = z.testzip()
    if bad:
        fail("bad CRC in member " + bad)
    for info in z.infolist():
        if info.compress_type != zipfile.ZIP_STORED:
            fail(info.filename + " is not stored")
    index = json.loads(gzip.decompress(z.read("index.json.gz")))
    if dump:
        print(json.dumps(index, indent=1))
    summary = []
    for e in index["elements"]:
        g = e["geometry"]
        arrays = {k: v for k, v in g.items() if isinstance(v, dict) and "filename" in v}
        decoded = {k: check_parquet(v["filename"], z.read(v["filename"]), v["item_count"], dump)
                   for k, v in arrays.items()}
        nv = g["vertices"]["item_count"]
        for k in ("triangles", "segments"):
            if k in decoded:
                for col in decoded[k].values():
                    if col and max(col) >= nv:
                        fail("%s: %s index out of range" % (e["name"], k))
        summary.append("%s %s %d vertices" % (g["type"], e["name"], nv))
    print("omf_check: OK " + path + ": " + "; ".join(summary))


if __name__ == "__main__":
    main()
