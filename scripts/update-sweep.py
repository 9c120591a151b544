#!/usr/bin/env python3
"""Section-edit sweep of `lode update` on a real wireframe, as a new user would try it.

The mesh (by default the Babbitt wireframe of ../shared/data/real, made a closed manifold with
`lode repair` first) is cut by `lode section` at fractions 0.10, 0.15, ..., 0.90 of its extent
along x, y and z; each section is pushed within its plane by each offset (default -15, +10 and
+25 model units: the Babbitt wireframe is in feet) and resampled at --step, and applied with a
plain `lode update`. For every edit it records the exit code and, for exit 0, checks the output
on its own: `lode check` on the whole output (closed, manifold, no self-intersections), every
control point an output vertex bit for bit, and the vertices the update did not move
bit-identical to the input (their count at most the report's ROI size). Prints one row per edit
and the totals; exits 1 when fewer than --min-pass of the edits pass, or when any exit 0 came
with an output that fails a check.

  scripts/update-sweep.py [--lode build/release/lode] [--mesh M] [--no-repair]
                          [--axes xyz] [--fractions 0.1:0.9:0.05] [--offsets -15,10,25] [--step 15]
                          [--jobs N] [--min-pass 0.97] [--keep DIR] [-- extra update options]
                          [--oblique N [--seed S]]

--oblique N adds N sections on planes of random orientation (uniform on the sphere) through
random points in the middle 60% of the box, each with every offset: real sections are seldom
on the axes.
"""
import argparse
import concurrent.futures
import json
import math
import random
import os
import pathlib
import struct
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
REAL = ROOT.parent / "shared" / "data" / "real"


def read_ply(path):
    """Vertices (list of (x, y, z) doubles as raw 24-byte keys) and face count of a binary PLY
    written by lode (double x y z, uchar uint lists)."""
    data = pathlib.Path(path).read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").split("\n")
    nv = nf = 0
    for line in header:
        if line.startswith("element vertex"):
            nv = int(line.split()[2])
        if line.startswith("element face"):
            nf = int(line.split()[2])
    verts = [data[end + 24 * i:end + 24 * i + 24] for i in range(nv)]
    return verts, nf


def read_csv_points(path):
    pts = []
    for line in pathlib.Path(path).read_text().splitlines():
        parts = [p for p in line.replace(";", ",").split(",")]
        if len(parts) < 4:
            continue
        try:
            pts.append(struct.pack("<ddd", float(parts[1]), float(parts[2]), float(parts[3])))
        except ValueError:
            continue
    return pts


# The created faces' angle histograms of the valid edits (summed at the end).
QUALITY = []
INHERITED = []  # (created under 20, under 5) the input had as bad there, per valid edit


def run(cmd):
    return subprocess.run(cmd, capture_output=True, text=True)


def one_edit(args, mesh, axis, frac, offset, work, extra):
    """axis: x, y or z (frac: where along it), or a plane (px, py, pz, nx, ny, nz) with frac its
    number."""
    if isinstance(axis, tuple):
        tag = f"p{int(frac):03d}{'+' if offset >= 0 else ''}{offset:g}"
        where = ["--plane", ",".join(f"{v:.9g}" for v in axis)]
    else:
        tag = f"{axis}{frac:.2f}{'+' if offset >= 0 else ''}{offset:g}"
        where = ["--axis", axis, "--at", f"{frac:.4f}"]
    lines = work / f"{tag}.csv"
    out = work / f"{tag}.ply"
    rep = work / f"{tag}.json"
    r = run([args.lode, "section", "--mesh", str(mesh)] + where + ["--offset", str(offset),
             "--step", str(args.step), "--out", str(lines), "--quiet"])
    if r.returncode != 0:
        return tag, "no-section", r.stderr.strip().splitlines()[-1:] or [""]
    r = run([args.lode, "update", "--mesh", str(mesh), "--lines", str(lines), "--out", str(out), "--report", str(rep)]
            + extra)
    msg = (r.stderr.strip().splitlines() or [""])[-1]
    if r.returncode != 0:
        # Exit 1 (ran, the result has defects) writes the output for inspection; exit 2 never.
        if out.exists() and r.returncode != 1:
            return tag, "FAIL", [f"exit {r.returncode} but {out.name} was written"]
        if out.exists() and not args.keep:
            out.unlink()
        why = msg[msg.find("HAS DEFECTS"):] if "HAS DEFECTS" in msg else msg
        return tag, f"exit{r.returncode}", [why[:200]]
    problems = []
    c = run([args.lode, "check", "--mesh", str(out), "--quiet"])
    if c.returncode != 0:
        problems.append("lode check: exit %d %s" % (c.returncode, (c.stderr.strip().splitlines() or [""])[-1][:100]))
    report = json.loads(rep.read_text())
    vin, _ = read_ply(work / "input.ply")
    vout, _ = read_ply(out)
    outset = set(vout)
    # Preprocessing may drop drawn points within --simplify-tolerance (1 mm) of the line; the
    # control points it keeps are the report's: all of them must be vertices (snap_ratio 1), and
    # the drawn points it dropped no farther from the output than that (max_snap_gap).
    missing = sum(1 for p in read_csv_points(lines) if p not in outset)
    if report["snap_ratio"] != 1:
        problems.append(f"snap_ratio {report['snap_ratio']}")
    merged = report["crossings_merged"]["max_gap_m"]
    if report["max_snap_gap_m"] > 1e-3 + 0.5 * merged:
        problems.append(f"max_snap_gap {report['max_snap_gap_m']:.3g} m (merges closed at most {merged:.3g} m)")
    changed = sum(1 for a, b in zip(vin, vout) if a != b)
    if changed > report["roi_vertices"]:
        problems.append(f"{changed} input vertices changed, more than the ROI's {report['roi_vertices']}")
    if len(vout) < len(vin):
        problems.append("input vertices were dropped")
    if not args.keep:
        for p in (lines, out, rep):
            p.unlink(missing_ok=True)
    if problems:
        return tag, "FAIL", problems
    created = report["quality"]["created_faces"]
    QUALITY.append(created["histogram_deg"])
    q = report["quality"]
    INHERITED.append((q["created_below_20_deg_inherited"], q["created_below_5_deg_inherited"]))
    h = created["histogram_deg"]
    low = h["0-5"] + h["5-10"] + h["10-20"]
    return tag, "ok", [f"roi {report['roi_vertices']} moved {report['vertices_moved']} "
                       f"gap {report['max_snap_gap_m']:.1e} m drawn points not vertices {missing}; "
                       f"created faces {created['faces']}: {low} under 20 deg, {h['0-5']} under 5"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lode", default=str(ROOT / "build" / "release" / "lode"))
    ap.add_argument("--mesh", default=str(REAL / "babbitt" / "Mpz.stl"))
    ap.add_argument("--no-repair", action="store_true", help="use the mesh as it is (it must be valid)")
    ap.add_argument("--axes", default="xyz")
    ap.add_argument("--fractions", default="0.1:0.9:0.05")
    ap.add_argument("--offsets", default="-15,10,25")
    ap.add_argument("--step", type=float, default=15)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--min-pass", type=float, default=0.97)
    ap.add_argument("--keep", default="", help="keep the edits and outputs in this folder")
    ap.add_argument("--oblique", type=int, default=0, help="also N sections on planes of random orientation")
    ap.add_argument("--seed", type=int, default=23, help="for --oblique")
    ap.add_argument("extra", nargs="*", help="options passed to every lode update (after --)")
    args = ap.parse_args()
    lo, hi, st = (float(v) for v in args.fractions.split(":"))
    fracs = []
    k = 0
    while lo + k * st <= hi + 1e-9:
        fracs.append(round(lo + k * st, 6))
        k += 1
    offsets = [float(v) for v in args.offsets.split(",")]
    tmp = tempfile.TemporaryDirectory(prefix="lode-sweep-")
    work = pathlib.Path(args.keep) if args.keep else pathlib.Path(tmp.name)
    work.mkdir(parents=True, exist_ok=True)
    mesh = work / "input.ply"
    if args.no_repair:
        r = run([args.lode, "convert", args.mesh, str(mesh), "--quiet"])
    else:
        r = run([args.lode, "repair", "--mesh", args.mesh, "--out", str(mesh), "--quiet"])
    if r.returncode != 0:
        print(f"cannot prepare {args.mesh}: {r.stderr.strip()}", file=sys.stderr)
        return 2
    c = run([args.lode, "check", "--mesh", str(mesh), "--quiet"])
    if c.returncode != 0:
        print(f"the prepared mesh is not valid: {c.stderr.strip()}", file=sys.stderr)
        return 2
    jobs = [(a, f, o) for a in args.axes for f in fracs for o in offsets] if args.axes else []
    if args.oblique > 0:
        pts = [struct.unpack("<ddd", v) for v in read_ply(mesh)[0]]
        lo3 = [min(p[d] for p in pts) for d in range(3)]
        hi3 = [max(p[d] for p in pts) for d in range(3)]
        rng = random.Random(args.seed)
        for k in range(args.oblique):
            c = [lo3[d] + (0.2 + 0.6 * rng.random()) * (hi3[d] - lo3[d]) for d in range(3)]
            z = 2 * rng.random() - 1
            t = 2 * math.pi * rng.random()
            n = [math.sqrt(1 - z * z) * math.cos(t), math.sqrt(1 - z * z) * math.sin(t), z]
            jobs += [(tuple(c + n), k, o) for o in offsets]
    rows = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as ex:
        futs = [ex.submit(one_edit, args, mesh, a, f, o, work, args.extra) for a, f, o in jobs]
        for fu in futs:
            tag, status, notes = fu.result()
            rows.append((tag, status, notes))
            print(f"{tag:14s} {status:10s} {'; '.join(notes)}", flush=True)
    counts = {}
    for _, s, _ in rows:
        counts[s] = counts.get(s, 0) + 1
    applied = [r for r in rows if r[1] != "no-section"]
    ok = sum(1 for r in applied if r[1] == "ok")
    bad = sum(1 for r in applied if r[1] == "FAIL")
    share = ok / len(applied) if applied else 0
    print(f"\n{len(rows)} edits, {len(applied)} applied: {ok} valid ({100 * share:.1f}%), "
          f"{bad} exit 0 with a defect; " + ", ".join(f"{k}: {v}" for k, v in sorted(counts.items())))
    if QUALITY:
        total = {k: sum(h[k] for h in QUALITY) for k in QUALITY[0]}
        n = sum(total.values())
        low = total["0-5"] + total["5-10"] + total["10-20"]
        print(f"faces the valid edits created: {n}, {100 * (n - low) / max(n, 1):.2f}% with every angle >= 20 deg, "
              f"{total['0-5']} under 5 deg")
        i20 = sum(i for i, _ in INHERITED)
        i5 = sum(i for _, i in INHERITED)
        print(f"  where the input had no face as bad at their vertices (the inherited ones aside: {i20} under 20, "
              f"{i5} under 5): {100 * (n - (low - i20)) / max(n, 1):.2f}% with every angle >= 20 deg, "
              f"{total['0-5'] - i5} under 5 deg")
    return 0 if (share >= args.min_pass and bad == 0) else 1


if __name__ == "__main__":
    sys.exit(main())
