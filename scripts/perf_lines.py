#!/usr/bin/env python3
"""Share of `perf record` samples by source line, function or file, innermost inlined frame
first (the release build inlines nearly everything into a few functions, so perf's own
report by symbol says little).

    perf record -F 2000 -g -o /tmp/perf.data target/release/raytracer render SCENE ...
    python3 scripts/perf_lines.py /tmp/perf.data target/release/raytracer --by line --top 40

Samples are located by mangled symbol plus offset and then given to addr2line, because
the binary is position independent: perf's addresses are where it was loaded. Demangled
names are not unique (a generic function has one copy per type) and led samples to the
wrong copy's lines.
"""
import argparse
import collections
import pathlib
import re
import subprocess


def symbol_addresses(binary):
    """Start address of every defined symbol, by mangled name."""
    out = subprocess.run(["nm", "--defined-only", binary], capture_output=True, text=True, check=True).stdout
    starts = {}
    for line in out.splitlines():
        parts = line.split(" ", 2)
        if len(parts) == 3:
            starts[parts[2]] = int(parts[0], 16)
    return starts


def leaf_addresses(data, binary, starts):
    """Each sample's innermost address in `binary`, counted; and the number of samples."""
    out = subprocess.run(["perf", "script", "-i", data, "-F", "ip,sym,symoff,dso", "--no-inline", "--no-demangle"],
                         capture_output=True, text=True, check=True).stdout
    name = pathlib.Path(binary).name
    counts, total, first = collections.Counter(), 0, True
    for line in out.splitlines():
        if not line.strip():
            first = True
            continue
        if not first:
            continue
        first = False
        total += 1
        m = re.match(r"\s*[0-9a-f]+\s+(\S+)\+0x([0-9a-f]+)\s+\((.*)\)", line)
        if m and name in m.group(3) and m.group(1) in starts:
            counts[starts[m.group(1)] + int(m.group(2), 16)] += 1
    return counts, total


def foreign(location):
    """Whether a source location is the standard library's or a dependency's."""
    return "/rustc/" in location or "/.cargo/registry/" in location


def innermost_frames(binary, addresses, own):
    """The innermost inlined (function, file:line) of each address; with `own`, the innermost
    one in this project's sources (so `f32::mul` counts for the function that multiplies)."""
    out = subprocess.run(["addr2line", "-a", "-i", "-f", "-C", "-e", binary, *map(hex, addresses)],
                         capture_output=True, text=True, check=True).stdout.splitlines()
    frames, current, i = {}, None, 0
    while i < len(out):
        if out[i].startswith("0x"):
            current = int(out[i], 16)
            i += 1
            continue
        location = out[i + 1].split(" ")[0]
        if not (own and foreign(location)):
            frames.setdefault(current, (out[i], location))
        i += 2
    return frames


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("data")
    ap.add_argument("binary")
    ap.add_argument("--by", choices=["line", "func", "file"], default="line")
    ap.add_argument("--top", type=int, default=40)
    ap.add_argument("--own", action="store_true",
                    help="attribute inlined std and dependency code to the project frame that called it")
    args = ap.parse_args()
    counts, total = leaf_addresses(args.data, args.binary, symbol_addresses(args.binary))
    frames = innermost_frames(args.binary, list(counts), args.own)
    shares = collections.Counter()
    for address, n in counts.items():
        function, location = frames.get(address, ("?", "?:?"))
        location = re.sub(r".*/src/", "", location)
        key = {"line": location, "func": function, "file": location.rsplit(":", 1)[0]}[args.by]
        shares[key] += n
    print(f"{total} samples, {sum(counts.values())} in {pathlib.Path(args.binary).name}")
    for key, n in shares.most_common(args.top):
        print(f"{100 * n / total:6.2f}%  {key}")


if __name__ == "__main__":
    main()
