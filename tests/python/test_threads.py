"""The GIL is released during every long call: four Python threads updating four models at once
(threads=1 each) finish faster than one thread doing the four, with the same results."""

import os
import threading
import time

import pytest

import lode
from conftest import without_timings


def run_serial(models, lines):
    return [m.update(lines, threads=1) for m in models]


def run_threaded(models, lines):
    reports = [None] * len(models)

    def work(k):
        reports[k] = models[k].update(lines, threads=1)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(len(models))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return reports


def test_four_threads_four_models(lens):
    mesh = lode.read_mesh(lens / "lens.ply")
    lines = lode.read_polylines(lens / "lines.csv")
    times = []
    for attempt in range(5):  # the machine may be busy: the best of five attempts counts
        serial_models = [lode.Model(mesh) for _ in range(4)]
        threaded_models = [lode.Model(mesh) for _ in range(4)]
        t0 = time.perf_counter()
        serial = run_serial(serial_models, lines)
        t1 = time.perf_counter()
        threaded = run_threaded(threaded_models, lines)
        t2 = time.perf_counter()
        times.append((t1 - t0, t2 - t1))
        # The same results whatever thread ran them.
        expected = without_timings(serial[0])
        assert all(without_timings(r) == expected for r in serial + threaded)
        assert all(m.mesh == serial_models[0].mesh for m in serial_models + threaded_models)
        if t2 - t1 < 0.95 * (t1 - t0):
            break
    best = min(times, key=lambda st: st[1] / st[0])
    print(f"one thread, four models: {best[0] * 1e3:.0f} ms; four threads: {best[1] * 1e3:.0f} ms "
          f"(speed-up {best[0] / best[1]:.2f}x; attempts {[(round(s, 3), round(p, 3)) for s, p in times]})")
    if best[1] >= 0.95 * best[0]:
        # Two threads cannot overlap on a machine whose cores are taken by other work; the GIL
        # release itself is checked by the next test, which does not need a free core.
        load, cores = os.getloadavg()[0], len(os.sched_getaffinity(0))
        if cores < 2 or load > cores:
            pytest.skip(f"machine busy (load {load:.1f} on {cores} cores): no speed-up to measure; {times}")
    assert best[1] < 0.95 * best[0], times


def test_python_runs_while_an_update_runs(lens):
    """Seen from one thread, whatever the core count: the interpreter keeps running Python while
    another thread is inside Model.update."""
    model = lode.Model(lode.read_mesh(lens / "lens.ply"))
    lines = lode.read_polylines(lens / "lines.csv")
    done = threading.Event()
    worker = threading.Thread(target=lambda: (model.update(lines, threads=1), done.set()))
    ticks = 0
    worker.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.0005)
    worker.join()
    assert ticks > 5
