"""lode.Model.update from Python against the C++ resident update (bench_update's BM_ModelUpdate),
on the same generated lens and acceptance lines (2 section loops, 6 open lines, a crossing pair,
5 m outside; rings 7). Each side builds a fresh model before every timed update, outside the
timing, so both time one update of the same model. Prints both times and the overhead.

    PYTHONPATH=build/release/python python3 bench/python_update_bench.py \
        --lode build/release/lode --bench-update build/release/bench/bench_update --triangles 1000000
"""

import argparse
import json
import pathlib
import statistics
import subprocess
import tempfile
import time

import lode

RINGS = 7  # bench_update's kAcceptanceRings


def cpp_times(bench_update, triangles, threads):
    env = None
    if threads:
        import os
        env = dict(os.environ, LODE_BENCH_THREADS=str(threads))
    out = subprocess.run([bench_update, f"--benchmark_filter=BM_ModelUpdate/{triangles}/",
                          "--benchmark_format=json"], capture_output=True, text=True, check=True, env=env)
    runs = [b for b in json.loads(out.stdout)["benchmarks"] if b.get("run_type", "iteration") == "iteration"]
    assert runs, f"bench_update has no BM_ModelUpdate/{triangles} (sizes are 100000 and 1000000)"
    return [r["real_time"] / 1e3 for r in runs]  # ms -> s, mean of its 3 iterations


def python_times(mesh, lines, reps, threads):
    times, inside = [], []
    for _ in range(reps):
        model = lode.Model(mesh)
        t = time.perf_counter()
        report = model.update(lines, rings=RINGS, threads=threads)
        times.append(time.perf_counter() - t)
        inside.append(report["timings_s"]["total"])  # the engine's own clock, inside the same call
        del model
    return times, inside, report


def main():
    a = argparse.ArgumentParser()
    a.add_argument("--lode", default="build/release/lode")
    a.add_argument("--bench-update", default="build/release/bench/bench_update")
    a.add_argument("--triangles", type=int, default=1000000)
    a.add_argument("--reps", type=int, default=3)
    a.add_argument("--threads", type=int, default=0)
    args = a.parse_args()
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        subprocess.run([args.lode, "generate", "--triangles", str(args.triangles), "--seed", "1", "--sections", "2",
                        "--open-lines", "6", "--crossing-pairs", "1", "--offset", "5", "--out", str(d / "lens.ply"),
                        "--lines-out", str(d / "lines.csv"), "--quiet"], check=True)
        mesh = lode.read_mesh(d / "lens.ply")
        lines = lode.read_polylines(d / "lines.csv")
    # Interleaved: C++, Python, C++, Python, so a change of load hits both sides.
    cpp, py, inside = [], [], []
    for _ in range(2):
        cpp += cpp_times(args.bench_update, args.triangles, args.threads)
        t, e, report = python_times(mesh, lines, args.reps, args.threads)
        py += t
        inside += e
    c, p = min(cpp), min(py)
    print(f"lens {mesh.num_faces} faces, {report['samples']} control points, ROI {report['roi_vertices']} vertices")
    print(f"C++ lode::Model::update (bench_update, mean of 3 per run): best {c * 1e3:.1f} ms, "
          f"median {statistics.median(cpp) * 1e3:.1f} ms  {[round(x * 1e3, 1) for x in cpp]}")
    print(f"Python lode.Model.update:                              best {p * 1e3:.1f} ms, "
          f"median {statistics.median(py) * 1e3:.1f} ms  {[round(x * 1e3, 1) for x in py]}")
    print(f"overhead (best / best): {100 * (p / c - 1):+.1f}%  (median / median: "
          f"{100 * (statistics.median(py) / statistics.median(cpp) - 1):+.1f}%)")
    # The same calls seen from inside: what the binding adds around the engine (converting the
    # lines, the lock, releasing the GIL, the report dict), free of the load drifting between
    # the two processes above.
    added = [w - e for w, e in zip(py, inside)]
    print(f"binding around the engine in the same call: median {statistics.median(added) * 1e3:.2f} ms "
          f"({100 * statistics.median(added) / statistics.median(inside):.2f}% of the engine's "
          f"{statistics.median(inside) * 1e3:.1f} ms)")


if __name__ == "__main__":
    main()
