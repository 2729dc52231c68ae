#!/usr/bin/env python3
"""Motion benchmark: p25's BBA streams against gltfpack's animation quantization, same clips.

For each corpus BVH clip:
  * p25: `p25enc -i CLIP.bvh -o clip.mp4` (the skeleton in a COLLADA description + one BBA
    stream, default tolerance = skeleton size / 2200), decoded back to BVH with p25dec; also
    p25 at gltfpack's measured worst error (--tolerance), for an equal-error size.
  * gltfpack (Debian's 0.18): the clip as glTF (`p25dec -i CLIP.bvh -o clip.glb`, exact TRS
    keys), packed with its default animation quantization (-ar 12 -at 16 -as 16) at the clip's
    frame rate (gltfpack resamples; it caps the rate at 100 Hz), with -cc (meshopt compression,
    the smallest) for the size and without it for the error (our glTF reader does not read
    EXT_meshopt_compression; the compression is lossless over the quantized keys).
Errors: `p25diff A.bvh B.bvh` (joint world positions by forward kinematics, every frame, joints
matched by name), in file units and in mm where the unit is known. Sizes are whole files (MP4
vs GLB, each with its skeleton). Prints a Markdown table; --json writes the rows.

usage: bench/run_motion.py [--build build/release] [--json out.json]
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.environ.get("P25_SHARED", os.path.join(os.path.dirname(ROOT), "shared"))

# Millimetres per file unit: CMU's cgspeed conversion uses ASF units (1/0.45 inch); the
# Bandai-Namco clips are in centimetres.
UNIT_MM = {"cmu": 25.4 / 0.45, "bandai_namco": 10.0}


def run(cmd):
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit("failed: " + " ".join(cmd) + "\n" + out.stderr)
    return out.stdout


def frame_rate(bvh):
    with open(bvh, encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.strip().lower().startswith("frame time"):
                return 1.0 / float(line.split(":")[1])
    sys.exit("no Frame Time in " + bvh)


def diff(tools, a, b):
    return json.loads(run([os.path.join(tools, "p25diff"), "--json", a, b]))


def p25(tools, clip, work, tolerance=None):
    mp4 = os.path.join(work, "p25.mp4")
    report = os.path.join(work, "p25.json")
    cmd = [os.path.join(tools, "p25enc"), "-q", "-i", clip, "-o", mp4, "--report", report]
    if tolerance:
        cmd += ["--tolerance", repr(tolerance)]
    run(cmd)
    back = os.path.join(work, "p25.bvh")
    run([os.path.join(tools, "p25dec"), "-q", "-i", mp4, "-o", back])
    with open(report) as f:
        rep = json.load(f)
    bba = sum(s["coded_bytes"] for s in rep["streams"] if s["kind"] == "bba")
    return {"bytes": os.path.getsize(mp4), "bba_bytes": bba, "diff": diff(tools, clip, back)}


def gltfpack(tools, clip, work, fps):
    src = os.path.join(work, "src.glb")
    run([os.path.join(tools, "p25dec"), "-q", "-i", clip, "-o", src])
    af = str(min(100, round(fps)))
    plain, packed = os.path.join(work, "gp.glb"), os.path.join(work, "gp_cc.glb")
    run(["gltfpack", "-i", src, "-o", plain, "-af", af])
    run(["gltfpack", "-i", src, "-o", packed, "-af", af, "-cc"])
    back = os.path.join(work, "gp.bvh")
    run([os.path.join(tools, "p25dec"), "-q", "-i", plain, "--fps", repr(fps), "-o", back])
    return {"bytes": os.path.getsize(packed), "plain_bytes": os.path.getsize(plain),
            "resample_hz": int(af), "diff": diff(tools, clip, back)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--json")
    args = ap.parse_args()
    tools = os.path.join(args.build, "tools")
    if not os.path.exists(os.path.join(tools, "p25enc")):
        sys.exit("p25enc not built: " + tools)
    if subprocess.run(["sh", "-c", "command -v gltfpack"], capture_output=True).returncode != 0:
        sys.exit("gltfpack not installed (scripts/setup.sh installs it)")
    clips = sorted(glob.glob(os.path.join(SHARED, "corpus/bvh/*/*.bvh")))
    if not clips:
        sys.exit("no BVH clips under " + SHARED + "/corpus/bvh")
    rows = []
    for clip in clips:
        kind = os.path.basename(os.path.dirname(clip))
        mm = UNIT_MM.get(kind, 0)
        fps = frame_rate(clip)
        with tempfile.TemporaryDirectory() as work:
            ours = p25(tools, clip, work)
            theirs = gltfpack(tools, clip, work, fps)
            equal = p25(tools, clip, work, tolerance=theirs["diff"]["max"])
        rows.append({"clip": os.path.relpath(clip, os.path.join(SHARED, "corpus/bvh")),
                     "bvh_bytes": os.path.getsize(clip), "fps": fps, "mm_per_unit": mm,
                     "p25": ours, "gltfpack": theirs, "p25_at_gltfpack_error": equal})
        print("done", clip, file=sys.stderr)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)

    def err(d, mm):
        return "%.2f mm" % (d * mm) if mm else "%.3g" % d

    print("| clip | fps | BVH bytes | p25 MP4 bytes (ratio) | p25 max / RMS error | gltfpack -cc bytes "
          "(ratio) | gltfpack max / RMS error | p25 at gltfpack's max error: bytes (ratio) |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        b, mm = r["bvh_bytes"], r["mm_per_unit"]
        o, g, e = r["p25"], r["gltfpack"], r["p25_at_gltfpack_error"]
        print("| %s | %.0f | %d | %d (%.1f:1) | %s / %s | %d (%.1f:1) | %s / %s | %d (%.1f:1) |" % (
            r["clip"], r["fps"], b, o["bytes"], b / o["bytes"], err(o["diff"]["max"], mm),
            err(o["diff"]["rms"], mm), g["bytes"], b / g["bytes"], err(g["diff"]["max"], mm),
            err(g["diff"]["rms"], mm), e["bytes"], b / e["bytes"]))


if __name__ == "__main__":
    main()
