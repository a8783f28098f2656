"""Interleaved before/after timing of two or more raytracer builds on one render.

The machines here change speed by 25% within an hour with no steal shown, so medians
taken minutes apart do not compare. Each round runs every binary once, in turn, and the
figure that carries over is the median over rounds of each binary's time divided by the
first binary's time in the same round.

    cp target/release/raytracer /tmp/before     # then change, rebuild
    python3 bench/pair.py --rounds 11 /tmp/before target/release/raytracer -- \
        ../shared/scenes/seed-ascii/Test1.txt --resolution 1920x1080 --spp 16

Everything after `--` goes to `raytracer render` (the output and the stats file are added).
Prints, per binary: median and minimum `render_ms`, and the median paired ratio with the
range of the middle half of the ratios.
"""
import argparse
import json
import pathlib
import statistics
import subprocess
import sys
import tempfile


def render_ms(binary, args, work):
    stats = work / "s.json"
    cmd = [binary, "render", *args, "-o", str(work / "o.png"), "--stats-json", str(stats), "--quiet"]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return json.loads(stats.read_text())["render_ms"]


def quartiles(v):
    q = statistics.quantiles(v, n=4) if len(v) > 1 else [v[0]] * 3
    return q[0], q[2]


def main():
    argv = sys.argv[1:]
    if "--" not in argv:
        sys.exit("usage: pair.py [--rounds N] BIN [BIN ...] -- RENDER ARGS")
    cut = argv.index("--")
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("bins", nargs="+")
    a = ap.parse_args(argv[:cut])
    render_args = argv[cut + 1:]
    times = {b: [] for b in a.bins}
    with tempfile.TemporaryDirectory() as d:
        work = pathlib.Path(d)
        for _ in range(a.rounds):
            for b in a.bins:
                times[b].append(render_ms(b, render_args, work))
    first = times[a.bins[0]]
    for b in a.bins:
        ratios = [t / f for t, f in zip(times[b], first)]
        lo, hi = quartiles(ratios)
        print(f"{b}: median {statistics.median(times[b]):.1f} ms, min {min(times[b]):.1f} ms, "
              f"ratio {statistics.median(ratios):.3f} (middle half {lo:.3f}-{hi:.3f}, {a.rounds} rounds)")


if __name__ == "__main__":
    main()
