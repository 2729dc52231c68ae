#!/usr/bin/env python3
"""Player benchmark (issue 7): how long p25play takes from opening an MP4 to its first rendered
frame, against p25dec's decode of the same file, and headless frames per second at 640x480.

For each scene: the MP4 is made once with p25enc (default settings) under BUILD/bench-data/.
"decode" is the median wall time of `p25dec -i X.mp4 --md5 -q` (decode plus the canonical MD5,
no file written), "rebuild" that of `p25info X.mp4` (the rebuild from the streams and a summary,
no dump); "first frame" the median wall time of `p25play X.mp4 --output F.png -q`
(process start, decode, flattening, EGL context, upload, one frame, PNG). "fps" comes from the
render times p25play prints for frames 2..N of `--frames 0:N` (draw + glReadPixels, no PNG
encode), as 1000 / median ms. Prints a Markdown table; --json writes the raw rows.

usage: bench/run_player.py [--build build/release] [--repeats 3] [--frames 12] [--json out.json]
"""
import argparse
import json
import lzma
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.environ.get("P25_SHARED", os.path.join(os.path.dirname(ROOT), "shared"))

SCENES = [  # (name, source relative to the shared folder or the repository)
    ("duck", os.path.join(ROOT, "examples/duck/duck.dae")),
    ("stormtrooper (skinned)", os.path.join(SHARED, "corpus/collada/threejs/stormtrooper/stormtrooper.dae")),
    ("bunny", os.path.join(SHARED, "corpus/meshes/bunny.ply")),
    ("igea", os.path.join(SHARED, "corpus/meshes/igea.ply")),
    ("igea_loop2", os.path.join(SHARED, "corpus/meshes/igea_loop2.ply.xz")),
]


def wall(cmd):
    t0 = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if out.returncode != 0:
        raise RuntimeError(" ".join(cmd) + ": " + out.stderr.strip()[:300])
    return dt, out.stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--frames", type=int, default=12)
    ap.add_argument("--json")
    args = ap.parse_args()
    tools = os.path.join(args.build, "tools")
    p25enc, p25dec, p25play, p25info = (os.path.join(tools, t)
                                        for t in ("p25enc", "p25dec", "p25play", "p25info"))
    if not os.path.exists(p25play):
        sys.exit("p25play not built (player/ needs GL, EGL, GLFW, GLM): " + p25play)
    data = os.path.join(args.build, "bench-data")
    os.makedirs(data, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix="p25-player-bench-")
    rows = []
    for name, src in SCENES:
        if not os.path.exists(src):
            print("skipping %s: %s not found" % (name, src), file=sys.stderr)
            continue
        stem = re.sub(r"[^a-z0-9_]+", "_", name.split(" ")[0])
        if src.endswith(".xz"):
            plain = os.path.join(data, os.path.basename(src)[:-3])
            if not os.path.exists(plain):
                with lzma.open(src) as f, open(plain, "wb") as g:
                    shutil.copyfileobj(f, g)
            src = plain
        mp4 = os.path.join(data, stem + ".mp4")
        if not os.path.exists(mp4):
            subprocess.run([p25enc, "-q", "-i", src, "-o", mp4], check=True)
        png = os.path.join(tmp, stem + ".png")
        dec = [wall([p25dec, "-q", "-i", mp4, "--md5"])[0] for _ in range(args.repeats)]
        # The rebuild alone: p25info reads the file and rebuilds the scene from its streams (and
        # prints a summary); p25dec --md5 also makes and hashes the canonical dump, which for
        # igea_loop2 is most of its time.
        rebuild = [wall([p25info, mp4])[0] for _ in range(args.repeats)]
        first = [wall([p25play, mp4, "--output", png, "-q"])[0] for _ in range(args.repeats)]
        _, out = wall([p25play, mp4, "--output", png, "--frames", "0:%d" % args.frames])
        render = [float(m) for m in re.findall(r"render ([0-9.]+) ms", out)]
        tris = re.search(r"([0-9]+) triangles", out)
        steady = render[1:] if len(render) > 1 else render
        row = {
            "scene": name,
            "triangles": int(tris.group(1)) if tris else 0,
            "mp4_bytes": os.path.getsize(mp4),
            "decode_s": statistics.median(dec),
            "rebuild_s": statistics.median(rebuild),
            "first_frame_s": statistics.median(first),
            "frame_ms": statistics.median(steady),
            "first_render_ms": render[0] if render else 0,
        }
        row["ratio"] = row["first_frame_s"] / row["decode_s"]
        row["ratio_rebuild"] = row["first_frame_s"] / row["rebuild_s"]
        row["fps"] = 1000.0 / row["frame_ms"] if row["frame_ms"] > 0 else 0
        rows.append(row)
        print("%s: done" % name, file=sys.stderr)
    shutil.rmtree(tmp, ignore_errors=True)
    print("| scene | triangles | MP4 bytes | p25dec --md5 s | p25info rebuild s | "
          "p25play first frame s | ratio to p25dec | ratio to rebuild | "
          "headless ms/frame (640x480) | fps |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print("| %s | %d | %d | %.3f | %.3f | %.3f | %.2f | %.2f | %.1f | %.1f |" % (
            r["scene"], r["triangles"], r["mp4_bytes"], r["decode_s"], r["rebuild_s"],
            r["first_frame_s"], r["ratio"], r["ratio_rebuild"], r["frame_ms"], r["fps"]))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
