#!/usr/bin/env python3
"""Whole-scene compression: p25enc's MPEG-4 Part 25 MP4 against Draco-compressed glTF.

For each scene of ../shared/corpus/{collada,x3d,gltf} that p25enc accepts and that has at least
one SC3DMC stream, plus the corpus meshes (bunny, nefertiti, igea, human_neutral):
  * input bytes  = the scene file + the texture files it loaded + external glTF buffers (.bin);
  * MP4 bytes    = p25enc -qp 12 (defaults otherwise: -qn 10 -qt 10 -qc 8 -qw 8, TFAN order);
  * Draco bytes  = p25dec -i SCENE -o scene.glb --embed-textures, then
                   draco_transcoder -i scene.glb -o draco.glb -qp 12 -qt 10 -qn 10 -qc 8
                   (the same scene as one .glb with Draco meshes and the same textures inside);
  * mesh bytes   = the same meshes alone: p25's SC3DMC samples (with their side info) against
                   the KHR_draco_mesh_compression buffer views of draco.glb; an attribute of
                   scene.glb that draco.glb lacks (draco_transcoder drops application
                   attributes) is named in the table, since Draco then coded less;
  * mesh share   = 1 - (scene description XML + texture bytes) / input bytes: how much of the
                   input is mesh arrays. Scenes with a mesh share of at least 80 % are flagged
                   "mesh-dominated" (the issue's target: >= 50:1 for those at 12-bit positions).
Writes a Markdown table (stdout, or --markdown FILE) and the raw rows (--json FILE).

usage: bench/run_scenes.py --build DIR [--markdown F] [--json F] [--only SUBSTRING ...]
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.environ.get("P25_SHARED", os.path.join(os.path.dirname(ROOT), "shared"))
SCENE_DIRS = ["collada", "x3d", "gltf"]
SCENE_EXTS = {".dae", ".x3d", ".xmt", ".gltf", ".glb"}
MESHES = ["meshes/bunny.ply", "meshes/nefertiti.ply", "meshes/igea.ply", "meshes/human_neutral.obj"]
MESH_DOMINATED = 0.8
DRACO = shutil.which("draco_transcoder") or "/usr/bin/draco_transcoder"


def corpus_scenes():
    out = []
    corpus = os.path.join(SHARED, "corpus")
    for d in SCENE_DIRS:
        for dirpath, _, files in os.walk(os.path.join(corpus, d)):
            for f in files:
                if os.path.splitext(f)[1].lower() in SCENE_EXTS:
                    out.append(os.path.relpath(os.path.join(dirpath, f), corpus))
    return sorted(out) + MESHES


def gltf_buffer_bytes(path):
    """Bytes of the external buffers a .gltf names (data: URIs are inside the file already)."""
    if not path.lower().endswith(".gltf"):
        return 0
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except (OSError, ValueError):
        return 0
    total = 0
    for b in doc.get("buffers", []):
        uri = b.get("uri", "")
        if uri and not uri.startswith("data:"):
            p = os.path.join(os.path.dirname(path), uri)
            if os.path.isfile(p):
                total += os.path.getsize(p)
    return total


def glb_json(path):
    """The JSON chunk of a .glb, or None."""
    import struct
    try:
        with open(path, "rb") as f:
            head = f.read(20)
            if len(head) < 20 or head[:4] != b"glTF":
                return None
            length = struct.unpack("<I", head[12:16])[0]
            return json.loads(f.read(length))
    except (OSError, ValueError):
        return None


def draco_mesh_bytes(doc):
    """Bytes of the Draco-compressed buffer views a .glb's primitives name."""
    views = doc.get("bufferViews", [])
    used = set()
    for m in doc.get("meshes", []):
        for p in m.get("primitives", []):
            ext = p.get("extensions", {}).get("KHR_draco_mesh_compression")
            if ext is not None:
                used.add(ext["bufferView"])
    return sum(views[i].get("byteLength", 0) for i in used if i < len(views))


def dropped_attributes(before, after):
    """Attribute names of before's primitives that after's same primitives lack."""
    out = set()
    for mb, ma in zip(before.get("meshes", []), after.get("meshes", [])):
        for pb, pa in zip(mb.get("primitives", []), ma.get("primitives", [])):
            out |= set(pb.get("attributes", {})) - set(pa.get("attributes", {}))
    return sorted(out)


def run(cmd):
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def measure(rel, tools, tmp):
    path = os.path.join(SHARED, "corpus", rel)
    mp4 = os.path.join(tmp, "out.mp4")
    report = os.path.join(tmp, "report.json")
    r = run([tools["p25enc"], "-i", path, "-o", mp4, "-qp", "12", "-q", "--no-progress",
             "--report", report])
    if r.returncode != 0:
        return None
    with open(report) as f:
        rep = json.load(f)
    streams = rep["streams"]
    sc3dmc = [s for s in streams if s["kind"] == "sc3dmc"]
    if not sc3dmc:
        return None
    textures = sum(s["raw_bytes"] for s in streams if s["kind"] == "texture")
    xml = sum(s["raw_bytes"] for s in streams if s["kind"] == "scene")
    scene_file = os.path.getsize(path)
    input_bytes = scene_file + textures + gltf_buffer_bytes(path)
    row = {
        "scene": rel,
        "input_bytes": input_bytes,
        "scene_file_bytes": scene_file,
        "texture_bytes": textures,
        "description_xml_bytes": xml,
        "mp4_bytes": os.path.getsize(mp4),
        "sc3dmc_bytes": sum(s["coded_bytes"] for s in sc3dmc),
        "meshes": len(sc3dmc),
        "mesh_share": max(0.0, 1.0 - (xml + textures) / input_bytes) if input_bytes else 0.0,
        "draco_bytes": None,
        "draco_mesh_bytes": None,
        "draco_dropped": [],
        "draco_error": "",
    }
    row["ratio"] = input_bytes / row["mp4_bytes"]
    glb = os.path.join(tmp, "scene.glb")
    draco = os.path.join(tmp, "draco.glb")
    for p in (glb, draco):
        if os.path.exists(p):
            os.remove(p)
    r = run([tools["p25dec"], "-i", path, "-o", glb, "--embed-textures", "-q"])
    if r.returncode != 0:
        row["draco_error"] = "p25dec: " + (r.stderr.strip().splitlines() or ["failed"])[-1]
    elif not os.path.exists(DRACO):
        row["draco_error"] = "no draco_transcoder"
    else:
        r = run([DRACO, "-i", glb, "-o", draco, "-qp", "12", "-qt", "10", "-qn", "10", "-qc", "8"])
        if r.returncode == 0 and os.path.exists(draco):
            row["draco_bytes"] = os.path.getsize(draco)
            row["draco_ratio"] = input_bytes / row["draco_bytes"]
            before, after = glb_json(glb), glb_json(draco)
            if before is not None and after is not None:
                row["draco_mesh_bytes"] = draco_mesh_bytes(after)
                row["draco_dropped"] = dropped_attributes(before, after)
        else:
            # draco_transcoder prints "Failed <file> <reason>" on stdout.
            msg = (r.stdout + r.stderr).strip().splitlines() or ["failed"]
            row["draco_error"] = msg[-1].split("\t")[-1]
    return row


def fmt(n):
    return f"{n:,}"


def markdown(rows, skipped, dominated_only=False):
    lines = [
        "| scene | meshes | input bytes | mesh share | MP4 bytes | ratio | Draco glb bytes | Draco ratio "
        "| mesh bytes: p25 / Draco |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if dominated_only and r["mesh_share"] < MESH_DOMINATED:
            continue
        flag = " **(mesh-dominated)**" if r["mesh_share"] >= MESH_DOMINATED else ""
        draco = fmt(r["draco_bytes"]) if r["draco_bytes"] else "failed: " + r["draco_error"]
        dratio = f"{r['draco_ratio']:.1f}:1" if r["draco_bytes"] else "-"
        meshes = "-"
        if r.get("draco_mesh_bytes"):
            meshes = f"{fmt(r['sc3dmc_bytes'])} / {fmt(r['draco_mesh_bytes'])}"
            if r["draco_dropped"]:
                meshes += " (Draco dropped " + ", ".join(r["draco_dropped"]) + ")"
        lines.append(f"| {r['scene']}{flag} | {r['meshes']} | {fmt(r['input_bytes'])} | "
                     f"{100 * r['mesh_share']:.0f} % | {fmt(r['mp4_bytes'])} | {r['ratio']:.1f}:1 | "
                     f"{draco} | {dratio} | {meshes} |")
    dom = [r for r in rows if r["mesh_share"] >= MESH_DOMINATED]
    lines.append("")

    def summary(name, rs):
        if not rs:
            return f"- {name}: none"
        ratios = [r["ratio"] for r in rs]
        both = [r for r in rs if r["draco_bytes"]]
        s = (f"- {name}: {len(rs)} scenes, ratio median {statistics.median(ratios):.1f}:1, "
             f"min {min(ratios):.1f}:1, max {max(ratios):.1f}:1, "
             f"{sum(1 for x in ratios if x >= 50)} at >= 50:1")
        if both:
            s += (f"; total MP4 {fmt(sum(r['mp4_bytes'] for r in both))} bytes vs Draco glb "
                  f"{fmt(sum(r['draco_bytes'] for r in both))} bytes over the {len(both)} scenes "
                  f"Draco took")
        fair = [r for r in both if r.get("draco_mesh_bytes") and not r["draco_dropped"]]
        if fair:
            p25m = sum(r["sc3dmc_bytes"] for r in fair)
            drm = sum(r["draco_mesh_bytes"] for r in fair)
            wins = sum(1 for r in fair if r["sc3dmc_bytes"] <= r["draco_mesh_bytes"])
            s += (f"; meshes alone (the {len(fair)} scenes where Draco kept every attribute): "
                  f"p25 {fmt(p25m)} vs Draco {fmt(drm)} bytes ({drm / p25m:.2f}x), p25 smaller "
                  f"or equal in {wins}")
        return s

    lines.append(summary("all scenes with a mesh stream", rows))
    lines.append(summary(f"mesh-dominated (mesh share >= {int(MESH_DOMINATED * 100)} %)", dom))
    lines.append(f"- not in the table: {skipped} corpus files p25enc refused or that have no "
                 "polygon mesh")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", required=True, help="the CMake build folder (tools/p25enc ...)")
    ap.add_argument("--markdown")
    ap.add_argument("--json")
    ap.add_argument("--only", nargs="*", help="keep scenes whose path contains one of these")
    ap.add_argument("--mesh-dominated", action="store_true",
                    help="list only mesh-dominated scenes in the table (the summary covers all)")
    args = ap.parse_args()
    tools = {t: os.path.join(args.build, "tools", t) for t in ("p25enc", "p25dec")}
    for t in tools.values():
        if not os.path.exists(t):
            sys.exit("not built: " + t)
    if not os.path.isdir(os.path.join(SHARED, "corpus")):
        sys.exit("no corpus at " + SHARED + " (set P25_SHARED)")
    scenes = corpus_scenes()
    if args.only:
        scenes = [s for s in scenes if any(o in s for o in args.only)]
    rows, skipped = [], 0
    with tempfile.TemporaryDirectory(prefix="p25-scenes-") as tmp:
        for rel in scenes:
            row = measure(rel, tools, tmp)
            if row is None:
                skipped += 1
                continue
            rows.append(row)
            print(f"{rel}: {row['ratio']:.1f}:1", file=sys.stderr)
    table = markdown(rows, skipped, args.mesh_dominated)
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(table)
    else:
        sys.stdout.write(table)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
