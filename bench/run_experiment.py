#!/usr/bin/env python3
"""The seed's SC3DMC experiment (thesis ch. 3.10, figures 3.8-3.10), with Draco and meshoptimizer.

For each corpus mesh up to igea_loop2 and each position quantization 6..15 bits per component:
TFAN, SVA and QBCR (p25, each mode's default prediction and binarization), Draco cl7 and
meshoptimizer, one bench/codec_bench process per cell (positions and connectivity; the seed's
meshes had no other attributes that mattered). Reported per cell:
  * encoding gain = 1 - coded bytes / raw bytes (float32 positions + int32 triangles; the seed
    measured against its 30-40 MB XML inputs, which only inflates the figure),
  * encode and decode times (median / best of the repeats, one process, this machine),
  * surface distortion: RMS and Hausdorff distance of the symmetric surface distance, sampled
    like the MESH/Metro tools, relative to the bounding-box diagonal.
Then the complexity ladder on igea_loop2 at 12 bits (decoded output in GB/s: positions and
triangles as float32/int32). Writes PNG plots (one per figure, a panel per mesh) when matplotlib
is installed, a Markdown table and the raw rows.

usage: bench/run_experiment.py [--build build/release] [--repeats 3] [--samples 200000]
                               [--meshes a,b] [--plots DIR] [--json F] [--markdown F]
"""
import argparse
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_codecs import SHARED, mesh_path  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MESHES = ["bunny.ply", "nefertiti.ply", "igea.ply", "human_neutral.obj", "igea_loop1.ply.xz",
          "igea_loop2.ply.xz"]
CODECS = ["p25-tfan", "p25-sva", "p25-qbcr", "draco-cl7", "meshopt"]
LABEL = {"p25-tfan": "TFAN", "p25-sva": "SVA", "p25-qbcr": "QBCR", "draco-cl7": "Draco cl7",
         "meshopt": "meshoptimizer"}
BITS = list(range(6, 16))


def run(bench, codec, mesh, bits, repeats, samples):
    cmd = [bench, codec, mesh, str(bits), "--repeats", str(repeats), "--decode-repeats",
           str(max(repeats, 3)), "--samples", str(samples)]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        return {"codec": codec, "mesh": mesh, "bits": bits, "error": out.stderr.strip()[:200]}
    row = json.loads(out.stdout)
    row["gain"] = 1.0 - row["bytes"] / row["raw_bytes"]
    # Decoded output: float32 positions + int32 triangles.
    out_bytes = row["vertices"] * 12 + row["triangles"] * 12
    row["decode_gbps"] = out_bytes / (row["decode_ms_min"] * 1e6) if row["decode_ms_min"] > 0 else 0
    return row


def plots(rows, meshes, out_dir):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no plots (scripts/setup.sh installs python3-matplotlib)",
              file=sys.stderr)
        return []
    os.makedirs(out_dir, exist_ok=True)
    figures = [("gain", "encoding gain (1 - coded / raw)", False, "experiment_gain.png"),
               ("encode_ms", "encode time (ms)", True, "experiment_encode.png"),
               ("hausdorff_rel", "Hausdorff distance / bbox diagonal", True,
                "experiment_distortion.png")]
    written = []
    for key, ylabel, log, name in figures:
        cols = 3
        nrows = (len(meshes) + cols - 1) // cols
        fig, axes = plt.subplots(nrows, cols, figsize=(4 * cols, 3 * nrows), squeeze=False)
        for i, mesh in enumerate(meshes):
            ax = axes[i // cols][i % cols]
            for codec in CODECS:
                pts = sorted((r["bits"], r[key]) for r in rows
                             if r.get("mesh_name") == mesh and r["codec"] == codec and key in r
                             and r[key] is not None and r[key] >= 0)
                if pts:
                    ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", markersize=3,
                            label=LABEL[codec])
            ax.set_title(mesh, fontsize=9)
            ax.set_xlabel("bits per component", fontsize=8)
            ax.set_ylabel(ylabel, fontsize=8)
            ax.tick_params(labelsize=7)
            if log:
                ax.set_yscale("log")
            ax.grid(alpha=0.3)
        for j in range(len(meshes), nrows * cols):
            axes[j // cols][j % cols].axis("off")
        axes[0][0].legend(fontsize=7)
        fig.tight_layout()
        path = os.path.join(out_dir, name)
        fig.savefig(path, dpi=80)
        plt.close(fig)
        written.append(path)
    return written


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--samples", type=int, default=200000)
    ap.add_argument("--meshes", default=",".join(MESHES))
    ap.add_argument("--plots", default=os.path.join(ROOT, "docs", "images"))
    ap.add_argument("--json")
    ap.add_argument("--markdown")
    args = ap.parse_args()
    bench = os.path.join(args.build, "bench", "codec_bench")
    if not os.path.exists(bench):
        sys.exit("codec_bench not built (needs libdraco-dev, libmeshoptimizer-dev): " + bench)
    data = os.path.join(args.build, "bench-data")
    os.makedirs(data, exist_ok=True)
    meshes = [m for m in args.meshes.split(",") if m]
    rows = []
    for m in meshes:
        path = mesh_path(m, data)
        name = m.replace(".xz", "")
        for bits in BITS:
            for codec in CODECS:
                r = run(bench, codec, path, bits, args.repeats, args.samples)
                r["mesh_name"] = name
                rows.append(r)
                print("%-18s %-10s %2d bits: %s" % (name, codec, bits, "error " + r["error"]
                      if "error" in r else "%.4f gain" % r["gain"]), file=sys.stderr)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    names = [m.replace(".xz", "") for m in meshes]
    written = plots(rows, names, args.plots)
    lines = []
    lines.append("| mesh | bits | " + " | ".join(
        "%s gain / enc ms / dec ms / Hausdorff" % LABEL[c] for c in CODECS) + " |")
    lines.append("|---|---|" + "---|" * len(CODECS))
    for name in names:
        for bits in BITS:
            cells = []
            for codec in CODECS:
                r = next((x for x in rows if x.get("mesh_name") == name and x["codec"] == codec
                          and x["bits"] == bits), None)
                if not r or "error" in r:
                    cells.append("-")
                    continue
                cells.append("%.1f%% / %.0f / %.1f / %.1e" % (
                    100 * r["gain"], r["encode_ms"], r["decode_ms_min"], r["hausdorff_rel"]))
            lines.append("| %s | %d | %s |" % (name, bits, " | ".join(cells)))
    ladder = [r for r in rows if r.get("mesh_name") == "igea_loop2.ply" and r["bits"] == 12
              and "error" not in r]
    if ladder:
        lines.append("")
        lines.append("Complexity ladder, igea_loop2 at 12 bits (decoded positions + triangles):")
        lines.append("")
        lines.append("| codec | bytes | bits/vertex | encode ms | decode ms (best) | decoded GB/s |")
        lines.append("|---|---|---|---|---|---|")
        for r in sorted(ladder, key=lambda x: x["decode_ms_min"]):
            lines.append("| %s | %d | %.2f | %.0f | %.1f | %.2f |" % (
                LABEL[r["codec"]], r["bytes"], r["bpv"], r["encode_ms"], r["decode_ms_min"],
                r["decode_gbps"]))
    text = "\n".join(lines) + "\n"
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(text)
    print(text)
    for p in written:
        print("plot:", p)


if __name__ == "__main__":
    main()
