#!/usr/bin/env python3
"""Draws the benchmark plots from the JSON that scripts/bench.sh leaves in build/bench/.

Usage: bench_plots.py [DIR]   (default build/bench; PNGs go to DIR/plots)

  pipelines_vs_size.png   every pipeline benchmark that takes the model size as argument: time
                          against triangles, one line per thread count (log-log)
  stages_<bench>.png      one per such benchmark with stage timings (counters ending in _ms):
                          the total and each stage against triangles, solid at the most threads,
                          dashed at one thread
  kernels_vs_size.png     the kernel benchmarks that take the model size, at every core
  roi_scaling.png         the ROI sweeps at the fixed 1M model (resident update, deformation
                          kernel): time against ROI vertices, threads 1 and 2, with stages
  summary.csv             every benchmark row: file, threads, name, argument, ms, counters
  soak.png                when DIR/soak.csv is there (scripts/soak.py): time, RSS and faces per
                          edit of the long soak of one resident model

Needs Debian's python3-matplotlib (scripts/bench.sh installs it).
"""
import csv
import glob
import json
import os
import re
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SIZES = {100000, 1000000, 4000000}
SCALING = {"pipeline", "update", "deform", "model"}
UNIT_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}


def load(directory):
    """Rows: (bench file, threads, family, arg, ms, counters)."""
    rows = []
    for path in sorted(glob.glob(os.path.join(directory, "*-t*.json"))):
        m = re.match(r"(.+)-t(\d+)\.json$", os.path.basename(path))
        if not m:
            continue
        name, threads = m.group(1), int(m.group(2))
        try:
            with open(path) as f:
                data = json.load(f)
        except (OSError, json.JSONDecodeError) as e:
            print(f"bench_plots: skipping {path}: {e}", file=sys.stderr)
            continue
        for b in data.get("benchmarks", []):
            if b.get("run_type") == "aggregate" or b.get("error_occurred"):
                continue
            parts = b["name"].split("/")
            family = parts[0]
            arg = None
            for p in parts[1:]:
                if re.fullmatch(r"-?\d+", p):
                    arg = int(p)
                    break
            ms = b["real_time"] * UNIT_MS.get(b.get("time_unit", "ns"), 1e-6)
            known = {"name", "family_index", "per_family_instance_index", "run_name", "run_type", "repetitions",
                     "repetition_index", "threads", "iterations", "real_time", "cpu_time", "time_unit", "label"}
            counters = {k: v for k, v in b.items() if k not in known and isinstance(v, (int, float))}
            rows.append((name, threads, family, arg, ms, counters, b.get("label", "")))
    return rows


def style(threads, most):
    return "-" if threads == most else "--"


def size_families(rows):
    """(file, family) -> {threads: [(triangles, ms, counters)]} for benchmarks taking the size."""
    fam = defaultdict(lambda: defaultdict(list))
    for name, t, family, arg, ms, c, _ in rows:
        if arg in SIZES and "RoiSweep" not in family:
            tris = c.get("triangles", arg)
            fam[(name, family)][t].append((tris, ms, c))
    for per_t in fam.values():
        for t in per_t:
            per_t[t].sort(key=lambda r: r[0])
    return {k: v for k, v in fam.items() if max(len(p) for p in v.values()) >= 2}


def stage_keys(points):
    keys = set()
    for _, _, c in points:
        keys.update(k for k in c if k.endswith("_ms") and k != "total_ms")  # the run's own total is drawn
    return sorted(keys)


def plot_pipelines(fams, out, scaling_only):
    chosen = {k: v for k, v in fams.items() if (k[0] in SCALING) == scaling_only}
    if not chosen:
        return None
    n = len(chosen)
    cols = min(3, n)
    rows_ = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows_, cols, figsize=(5 * cols, 3.6 * rows_), squeeze=False)
    for ax, ((name, family), per_t) in zip(axes.flat, sorted(chosen.items())):
        most = max(per_t)
        for t in sorted(per_t):
            pts = per_t[t]
            ax.plot([p[0] for p in pts], [p[1] / 1e3 for p in pts], style(t, most), marker="o", label=f"{t} thread(s)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(f"{family} (bench_{name})", fontsize=9)
        ax.set_xlabel("model triangles")
        ax.set_ylabel("time (s)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.tight_layout()
    path = os.path.join(out, "pipelines_vs_size.png" if scaling_only else "kernels_vs_size.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_stages(fams, out):
    paths = []
    for (name, family), per_t in sorted(fams.items()):
        keys = set()
        for pts in per_t.values():
            keys.update(stage_keys(pts))
        if not keys:
            continue
        most = max(per_t)
        fig, ax = plt.subplots(figsize=(7, 4.5))
        colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        for i, key in enumerate(["total"] + sorted(keys)):
            colour = "black" if key == "total" else colours[(i - 1) % len(colours)]
            for t in sorted(per_t):
                pts = per_t[t]
                xs = [p[0] for p in pts]
                ys = [p[1] / 1e3 if key == "total" else p[2].get(key, float("nan")) / 1e3 for p in pts]
                if all(y != y or y <= 0 for y in ys):
                    continue
                label = (key[:-3] if key != "total" else "total") + f" ({t}t)"
                ax.plot(xs, ys, style(t, most), marker="o", color=colour, label=label, linewidth=1.5 if key == "total" else 1)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("model triangles")
        ax.set_ylabel("time (s)")
        ax.set_title(f"{family} (bench_{name}): stages; solid {most} threads, dashed 1", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6, ncol=2, loc="upper left")
        fig.tight_layout()
        path = os.path.join(out, f"stages_{name}_{family}.png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def plot_roi(rows, out):
    sweeps = defaultdict(lambda: defaultdict(list))
    for name, t, family, arg, ms, c, _ in rows:
        if "RoiSweep" in family and "roi_vertices" in c:
            sweeps[(name, family)][t].append((c["roi_vertices"], ms, c))
    if not sweeps:
        return None
    fig, axes = plt.subplots(1, len(sweeps), figsize=(6.5 * len(sweeps), 4.5), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, ((name, family), per_t) in zip(axes.flat, sorted(sweeps.items())):
        most = max(per_t)
        keys = set()
        for pts in per_t.values():
            pts.sort(key=lambda r: r[0])
            keys.update(stage_keys(pts))
        for i, key in enumerate(["total"] + sorted(keys)):
            colour = "black" if key == "total" else colours[(i - 1) % len(colours)]
            for t in sorted(per_t):
                pts = per_t[t]
                ys = [p[1] / 1e3 if key == "total" else p[2].get(key, float("nan")) / 1e3 for p in pts]
                if all(y != y or y <= 0 for y in ys):
                    continue
                ax.plot([p[0] for p in pts], ys, style(t, most), marker="o", color=colour,
                        label=(key[:-3] if key != "total" else "total") + f" ({t}t)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("ROI vertices (1M-triangle model)")
        ax.set_ylabel("time (s)")
        ax.set_title(f"{family} (bench_{name}); solid {most} threads, dashed 1", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6, ncol=2, loc="upper left")
    fig.tight_layout()
    path = os.path.join(out, "roi_scaling.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_soak(directory, out):
    """The long soak's curve (scripts/soak.py writes soak.csv: edit, seconds, faces, rss_mb)."""
    path = os.path.join(directory, "soak.csv")
    if not os.path.exists(path):
        return None
    edit, ms, faces, rss = [], [], [], []
    with open(path) as f:
        for row in csv.DictReader(f):
            edit.append(int(row["edit"]))
            ms.append(1e3 * float(row["seconds"]))
            faces.append(int(row["faces"]))
            rss.append(float(row["rss_mb"]))
    if not edit:
        return None
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    axes[0].plot(edit, ms, ",", alpha=0.5)
    # A running median over 100 edits: the trend under the per-edit scatter.
    w = 100
    med = [sorted(ms[max(0, i - w):i + 1])[len(ms[max(0, i - w):i + 1]) // 2] for i in range(len(ms))]
    axes[0].plot(edit, med, "-", color="black", linewidth=1, label="median of the last 100")
    axes[0].set_ylabel("ms per edit")
    axes[0].legend(loc="upper left")
    axes[1].plot(edit, rss, "-")
    axes[1].set_ylabel("RSS (MB)")
    axes[2].plot(edit, faces, "-")
    axes[2].set_ylabel("faces")
    axes[2].set_xlabel("edit")
    fig.suptitle("Soak: one resident model, successive section edits")
    fig.tight_layout()
    png = os.path.join(out, "soak.png")
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png


def write_csv(rows, path):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["bench", "threads", "benchmark", "arg", "ms", "label", "counters"])
        for name, t, family, arg, ms, c, label in rows:
            w.writerow([name, t, family, "" if arg is None else arg, f"{ms:.4f}", label,
                        " ".join(f"{k}={v:.6g}" for k, v in sorted(c.items()))])


def main():
    directory = sys.argv[1] if len(sys.argv) > 1 else "build/bench"
    out = os.path.join(directory, "plots")
    os.makedirs(out, exist_ok=True)
    rows = load(directory)
    made = [plot_soak(directory, out)]
    if not rows and not made[0]:
        print(f"bench_plots: no benchmark JSON (nor soak.csv) in {directory}", file=sys.stderr)
        return 1
    if rows:
        fams = size_families(rows)
        made += [plot_pipelines(fams, out, True), plot_pipelines(fams, out, False), plot_roi(rows, out)]
        made += plot_stages({k: v for k, v in fams.items() if k[0] in SCALING}, out)
        write_csv(rows, os.path.join(directory, "summary.csv"))
    made = [p for p in made if p]
    for p in made:
        print(f"bench_plots: wrote {p}")
    return 0 if made else 1


if __name__ == "__main__":
    sys.exit(main())
