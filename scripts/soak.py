#!/usr/bin/env python3
"""The long soak of issue 27: one resident model takes N successive section edits (default 10,000).

Runs the test-sized soak's own code (tests/soak_test: sections cut at random positions with
lode::section, pushed -3..+3 m, a fixed seed; every result valid, the whole mesh checked every
100 edits, every vertex beyond an edit's reach bit-identical) for N edits, writes each edit's
time, faces and resident memory to DIR/soak.csv, draws DIR/plots/soak.png with
scripts/bench_plots.py, and checks the two lines of the issue:

  - the RSS after the last edit within 5% of the RSS after edit N/10 (1,000 of 10,000);
  - the median time of the last N/10 edits within 10% of the median of the first N/10.

  scripts/soak.py [--edits 10000] [--test build/release/tests/soak_test] [--dir build/bench]

Exits 1 when the soak test fails or either line does not hold (the figures are printed).
Takes ~5 minutes per 10,000 edits on the project's 2-core machine (more as the model grows).
"""
import argparse
import csv
import os
import pathlib
import re
import statistics
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
LINE = re.compile(r"^(\d+) (\S+) s (\d+) faces (\S+) MB (\d+) points$")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--edits", type=int, default=10000)
    ap.add_argument("--test", default=str(ROOT / "build" / "release" / "tests" / "soak_test"))
    ap.add_argument("--dir", default=str(ROOT / "build" / "bench"))
    a = ap.parse_args()
    if a.edits < 20:
        ap.error("--edits: must be at least 20")
    env = dict(os.environ, LODE_SOAK_EDITS=str(a.edits), LODE_SOAK_TRACE="1")
    run = subprocess.run([a.test], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    rows = []
    for line in run.stdout.splitlines():
        m = LINE.match(line.strip())
        if m:
            rows.append((int(m[1]), float(m[2]), int(m[3]), float(m[4])))
        elif any(k in line for k in ("edits applied", "Failure", "FAILED", "exception", "Expected", "edit ")):
            print(line)
    os.makedirs(a.dir, exist_ok=True)
    path = os.path.join(a.dir, "soak.csv")
    with open(path + ".tmp", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["edit", "seconds", "faces", "rss_mb"])
        w.writerows(rows)
    os.replace(path + ".tmp", path)
    # The plot needs Debian's matplotlib (as scripts/bench.sh installs it) and that python3.
    subprocess.run([str(ROOT / "scripts" / "setup.sh"), "python3-matplotlib"], check=False, stdout=subprocess.DEVNULL)
    python = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
    subprocess.run([python, str(ROOT / "scripts" / "bench_plots.py"), a.dir], check=False)
    ok = run.returncode == 0
    if not ok:
        print(f"soak: the soak test failed (exit {run.returncode}); {len(rows)} edits recorded")
    if len(rows) < 20:
        print("soak: too few edits applied to measure")
        return 1
    tenth = max(len(rows) // 10, 1)
    rss_early, rss_end = rows[tenth - 1][3], rows[-1][3]
    t_first = statistics.median(r[1] for r in rows[:tenth])
    t_last = statistics.median(r[1] for r in rows[-tenth:])
    rss_ok = rss_end <= 1.05 * rss_early
    time_ok = t_last <= 1.10 * t_first
    print(f"soak: {len(rows)} edits applied of {a.edits}; faces {rows[0][2]} -> {rows[-1][2]}")
    print(f"  RSS after edit {rows[tenth - 1][0] + 1}: {rss_early:.1f} MB, at the end {rss_end:.1f} MB "
          f"({100 * (rss_end / rss_early - 1):+.1f}%, within 5%: {'yes' if rss_ok else 'NO'})")
    print(f"  median time, first {tenth} edits {1e3 * t_first:.2f} ms, last {tenth} {1e3 * t_last:.2f} ms "
          f"({100 * (t_last / t_first - 1):+.1f}%, within 10%: {'yes' if time_ok else 'NO'})")
    print(f"  curve: {path}, {os.path.join(a.dir, 'plots', 'soak.png')}")
    return 0 if ok and rss_ok and time_ok else 1


if __name__ == "__main__":
    sys.exit(main())
