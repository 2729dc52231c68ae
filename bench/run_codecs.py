#!/usr/bin/env python3
"""SC3DMC benchmark: p25 TFAN against Draco (cl7, cl10) and meshoptimizer, same machine, same run.

Grid: meshes (bunny, nefertiti, igea, human_neutral, igea_loop1, igea_loop2) x position bits
(8 10 11 12 14) x {positions, positions+normals}. One bench/codec_bench process per cell, so
peak memory belongs to one codec. Writes a Markdown table (stdout or --markdown FILE) and the raw
rows (--json FILE). igea_loop1/2 are unpacked from ../shared/corpus/meshes/*.ply.xz into the
build folder first.

usage: bench/run_codecs.py [--build build/release] [--repeats 5] [--quick] [--json F] [--markdown F]
"""
import argparse
import json
import lzma
import os
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.environ.get("P25_SHARED", os.path.join(os.path.dirname(ROOT), "shared"))
MESHES = ["bunny.ply", "nefertiti.ply", "igea.ply", "human_neutral.obj", "igea_loop1.ply.xz",
          "igea_loop2.ply.xz"]
CODECS = ["p25-tfanc", "p25-tfanc-qn9", "p25-tfan", "draco-cl7", "draco-cl10", "meshopt"]
# p25-tfanc: p25enc's default, TFAN with context-coded connectivity (docs/bitstream.md 1.4.1);
# p25-tfan: the Open3DGC sub-streams (p25enc --o3dgc).
# Normals are quantized to 10 bits for every codec; p25's 10-bit normals (SC3DMC surface-normal
# prediction) come out about twice as precise as Draco's 10-bit octahedral ones (the table's
# angular errors), so p25 also runs at 9 normal bits ("-qn9" codecs, positions+normals rows
# only), the setting whose error is closest to Draco's 10 bits.
BITS = [8, 10, 11, 12, 14]


def mesh_path(name, data):
    src = os.path.join(SHARED, "corpus", "meshes", name)
    if not name.endswith(".xz"):
        return src
    out = os.path.join(data, name[:-3])
    if not os.path.exists(out):
        with lzma.open(src) as fi, open(out + ".tmp", "wb") as fo:
            shutil.copyfileobj(fi, fo)
        os.rename(out + ".tmp", out)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="11 bits only, no loop meshes")
    ap.add_argument("--meshes", nargs="*")
    ap.add_argument("--codecs", nargs="*")
    ap.add_argument("--bits", nargs="*", type=int)
    ap.add_argument("--json")
    ap.add_argument("--markdown")
    args = ap.parse_args()
    bench = os.path.join(args.build, "bench", "codec_bench")
    if not os.path.exists(bench):
        sys.exit("not built: " + bench)
    data = os.path.join(args.build, "bench-data")
    os.makedirs(data, exist_ok=True)
    meshes = args.meshes or (MESHES[:4] if args.quick else MESHES)
    bits = args.bits or ([11] if args.quick else BITS)
    codecs = args.codecs or CODECS
    rows = []
    for m in meshes:
        path = mesh_path(m, data)
        for normals in (False, True):
            for b in bits:
                for c in codecs:
                    qn9 = c.endswith("-qn9")
                    if qn9 and not normals:
                        continue
                    reps = args.repeats if "loop2" not in m else max(1, min(args.repeats, 3))
                    cmd = [bench, c[:-4] if qn9 else c, path, str(b),
                           "--repeats", str(reps)]
                    if normals:
                        cmd.append("--normals")
                    if qn9:
                        cmd += ["--normal-bits", "9"]
                    r = subprocess.run(cmd, capture_output=True, text=True)
                    if r.returncode != 0:
                        rows.append({"codec": c, "mesh": m, "bits": b, "normals": normals,
                                     "error": r.stderr.strip()[-300:]})
                    else:
                        row = json.loads(r.stdout)
                        row["mesh"] = m
                        row["codec"] = c
                        rows.append(row)
                    print(json.dumps(rows[-1]), file=sys.stderr)
    lines = ["| mesh | attrs | bits | codec | bytes | bpv | enc ms | dec ms | enc peak MB over input | RMS/diag | Hausdorff/diag | normal err mean / max deg |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        attrs = "pos+nrm" if r["normals"] else "pos"
        if "error" in r:
            lines.append(f"| {r['mesh']} | {attrs} | {r['bits']} | {r['codec']} | error: {r['error'][:60]} | | | | | | | |")
            continue
        lines.append(f"| {r['mesh']} | {attrs} | {r['bits']} | {r['codec']} | {r['bytes']} | {r['bpv']:.2f} | "
                     f"{r['encode_ms']:.1f} | {r['decode_ms']:.1f} | {r['encode_peak_rss_above_input_kb']/1024:.1f} | "
                     f"{r['rms_rel']:.2e} | {r['hausdorff_rel']:.2e} | "
                     + (f"{r['normal_mean_deg']:.3f} / {r['normal_max_deg']:.3f} |" if r['normals'] else "|"))
    table = "\n".join(lines) + "\n"
    if args.markdown:
        with open(args.markdown, "w") as fh:
            fh.write(table)
    print(table)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
