#!/usr/bin/env python3
"""Reader benchmark: p25's COLLADA and X3D readers against assimp, same machine, same run.

For each file: median time over REPEATS reads in one process and that process's peak RSS, one
process per (reader, file). Files: the largest corpus COLLADA and X3D scenes, plus a large
generated scene (the Igea scan, 134k vertices, written as COLLADA and X3D by p25dec).
Prints a Markdown table; --json writes the raw rows.

usage: bench/run_readers.py [--build build/release] [--repeats 5] [--json out.json]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.environ.get("P25_SHARED", os.path.join(os.path.dirname(ROOT), "shared"))

CORPUS_FILES = [
    "corpus/collada/threejs/stormtrooper/stormtrooper.dae",
    "corpus/collada/khronos_cts/StandardDataSets/collada/library_controllers/controller/skin/skin_long_tube/skin_long_tube.dae",
    "corpus/collada/assimp/COLLADA.dae",
    "corpus/collada/assimp/duck.dae",
    "corpus/x3d/hanim/HAnim1SpecificationLOA3Animation.x3d",
    "corpus/x3d/assimp/models/X3D/ComputerKeyboard.x3d",
    "corpus/x3d/hanim/DiamondManLOA2.x3d",
]


def run(bench, reader, path, repeats):
    out = subprocess.run([bench, reader, path, str(repeats)], capture_output=True, text=True)
    if out.returncode != 0:
        return {"reader": reader, "file": path, "error": out.stderr.strip()[:200]}
    return json.loads(out.stdout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json")
    args = ap.parse_args()
    bench = os.path.join(args.build, "bench", "reader_bench")
    p25dec = os.path.join(args.build, "tools", "p25dec")
    if not os.path.exists(bench):
        sys.exit("reader_bench not built (needs libassimp-dev): " + bench)
    files = [os.path.join(SHARED, f) for f in CORPUS_FILES if os.path.exists(os.path.join(SHARED, f))]
    gen = os.path.join(args.build, "bench-data")
    os.makedirs(gen, exist_ok=True)
    igea = os.path.join(SHARED, "corpus/meshes/igea.ply")
    if os.path.exists(igea):
        for ext in ("dae", "x3d"):
            out = os.path.join(gen, "igea." + ext)
            if not os.path.exists(out):
                subprocess.run([p25dec, "-q", "-i", igea, "-o", out], check=True)
            files.append(out)
    rows = []
    for f in files:
        a = run(bench, "p25", f, args.repeats)
        b = run(bench, "assimp", f, args.repeats)
        rows.append((f, a, b))
    print("| file | p25 ms | assimp ms | speed-up | p25 peak MB | assimp peak MB | memory ratio | triangles p25/assimp |")
    print("|---|---|---|---|---|---|---|---|")
    speedups, mems = [], []
    for f, a, b in rows:
        name = os.path.relpath(f, SHARED) if f.startswith(SHARED) else os.path.basename(f) + " (generated)"
        if "error" in a or "error" in b:
            print(f"| {name} | {a.get('error', a.get('median_ms'))} | {b.get('error', b.get('median_ms'))} | | | | | |")
            continue
        s = b["median_ms"] / a["median_ms"] if a["median_ms"] > 0 else float("inf")
        m = a["peak_rss_kb"] / b["peak_rss_kb"]
        speedups.append(s)
        mems.append(m)
        print(f"| {name} | {a['median_ms']:.1f} | {b['median_ms']:.1f} | {s:.2f}x | "
              f"{a['peak_rss_kb']/1024:.1f} | {b['peak_rss_kb']/1024:.1f} | {m:.2f} | "
              f"{a['triangles']}/{b['triangles']} |")
    if speedups:
        print(f"\nmedian speed-up {statistics.median(speedups):.2f}x (min {min(speedups):.2f}x); "
              f"median peak-memory ratio p25/assimp {statistics.median(mems):.2f} (max {max(mems):.2f})")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump([{"file": f, "p25": a, "assimp": b} for f, a, b in rows], fh, indent=1)


if __name__ == "__main__":
    main()
