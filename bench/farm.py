"""The farm's scaling and overhead on this machine: a 16-part job (4x4 regions of Test2) on a
Dask LocalCluster of 1 worker and of 2 workers (1 task slot each, the renderer on 1 thread a
part), beside the same render on one machine with 1 and 2 threads. Rounds interleave the
cases (this machine's speed drifts); medians are quoted.

    .venv/bin/python bench/farm.py [--rounds 3] [--append]

Overhead a part = (job wall time - the renderer's time summed over the parts / workers) / parts:
what planning, Dask, shipping the scene and EXRs, writing the parts and merging cost beyond the
renderer's processes (whose time includes loading the scene for each part).
More machines are a Dask deployment question (a scheduler and workers elsewhere), not code.
"""
import argparse
import datetime
import os
import pathlib
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import distributed

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "farm"))
from raytracer_farm import plan_job, run_job  # noqa: E402
from raytracer_farm.job import Binary  # noqa: E402

SCENE = ROOT.parent / "shared" / "scenes" / "seed-ascii" / "Test2.txt"
OPTIONS = ["--integrator", "path", "--resolution", "640x360", "--spp", "64"]


def one_machine(binary, threads, work):
    start = time.perf_counter()
    subprocess.run([binary.path, "render", SCENE, "-o", work / "one.exr", "--quiet", "--threads",
                    str(threads), *OPTIONS], check=True)
    return time.perf_counter() - start


def farm(binary, client, workers, work):
    job_dir = work / f"job{workers}"
    shutil.rmtree(job_dir, ignore_errors=True)
    start = time.perf_counter()
    job = plan_job(binary, SCENE, str(work / f"farm{workers}.exr"), job_dir, None, "4x4", 1, OPTIONS)
    planned = time.perf_counter() - start
    report = run_job(job, client, binary, threads=1, quiet=True)
    wall = time.perf_counter() - start
    return wall, report.render_seconds, len(job.tasks), planned


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--append", action="store_true", help="append the table to bench/RESULTS.md")
    a = ap.parse_args()
    binary = Binary.find(None)
    work = pathlib.Path(tempfile.mkdtemp(prefix="farm-bench-"))
    clusters, startup = {}, {}
    for n in (1, 2):
        t = time.perf_counter()
        cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                           dashboard_address=":0", host="127.0.0.1")
        clusters[n] = (cluster, distributed.Client(cluster))
        startup[n] = time.perf_counter() - t
    rows = {k: [] for k in ("one1", "one2", "farm1", "farm2")}
    render = {1: [], 2: []}
    plans = []
    tasks = 0
    for _ in range(a.rounds):
        rows["one1"].append(one_machine(binary, 1, work))
        rows["one2"].append(one_machine(binary, 2, work))
        for n in (1, 2):
            wall, seconds, tasks, planned = farm(binary, clusters[n][1], n, work)
            plans.append(planned)
            rows[f"farm{n}"].append(wall)
            render[n].append(seconds)
    for cluster, client in clusters.values():
        client.close()
        cluster.close()
    shutil.rmtree(work, ignore_errors=True)
    med = {k: statistics.median(v) for k, v in rows.items()}
    overhead = {n: (med[f"farm{n}"] - statistics.median(render[n]) / n) / tasks for n in (1, 2)}
    load = " ".join(f"{x:.1f}" for x in os.getloadavg())
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        f"## {now} farm scaling (issue 31): Test2 {OPTIONS[3]} path {OPTIONS[5]} spp, "
        f"{tasks} parts (4x4 regions), {a.rounds} rounds, medians (load {load})",
        "",
        "| case | wall | notes |",
        "|---|---|---|",
        f"| one machine, 1 thread | {med['one1']:.2f} s | `raytracer render --threads 1` |",
        f"| one machine, 2 threads | {med['one2']:.2f} s | {med['one1'] / med['one2']:.2f}x the 1-thread render |",
        f"| farm, 1 worker | {med['farm1']:.2f} s | {med['farm1'] / med['one1']:.2f}x the 1-thread "
        f"render (each part loads the scene); overhead {overhead[1] * 1e3:.0f} ms a part; plan "
        f"{statistics.median(plans) * 1e3:.0f} ms; cluster start {startup[1]:.1f} s (not in the wall time) |",
        f"| farm, 2 workers | {med['farm2']:.2f} s | speed-up {med['farm1'] / med['farm2']:.2f}x over 1 "
        f"worker; overhead {overhead[2] * 1e3:.0f} ms a part; cluster start {startup[2]:.1f} s |",
        "",
    ]
    text = "\n".join(lines)
    print(text)
    if a.append:
        with open(ROOT / "bench" / "RESULTS.md", "a") as f:
            f.write("\n" + text)


if __name__ == "__main__":
    main()
