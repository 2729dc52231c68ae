#!/usr/bin/env python3
"""Writes sources/sphere_corner_normals.obj: a UV sphere whose face corners each have their own
normal index (as COLLADA exporters write per-corner normals), for the welded-sample rows."""
import math
import os

RINGS, SEGMENTS = 8, 12


def main():
    points = []
    for r in range(RINGS + 1):
        th = math.pi * r / RINGS
        for k in range(SEGMENTS):
            ph = 2 * math.pi * k / SEGMENTS
            points.append((math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)))

    def index(r, k):
        return r * SEGMENTS + (k % SEGMENTS)

    faces = []
    for r in range(RINGS):
        for k in range(SEGMENTS):
            a, b, c, d = index(r, k), index(r + 1, k), index(r + 1, k + 1), index(r, k + 1)
            if r > 0:
                faces.append((a, b, d))
            if r + 1 < RINGS:
                faces.append((b, c, d))
    lines = ["# p25 conformance source: an 8 x 12 UV sphere, a normal per face corner "
             "(made by conformance/make_sphere.py)"]
    lines += ["v %.6f %.6f %.6f" % p for p in points]
    normals, face_lines = [], []
    for f in faces:
        corners = []
        for v in f:
            normals.append("vn %.6f %.6f %.6f" % points[v])
            corners.append("%d//%d" % (v + 1, len(normals)))
        face_lines.append("f " + " ".join(corners))
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "sources",
                       "sphere_corner_normals.obj")
    with open(out, "w") as f:
        f.write("\n".join(lines + normals + face_lines) + "\n")


if __name__ == "__main__":
    main()
