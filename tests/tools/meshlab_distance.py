#!/usr/bin/env python3
"""Independent surface distance for p25diff's agreement test: MeshLab's Hausdorff distance filter
(pymeshlab, in the venv scripts/setup.sh makes), sampling vertices and faces of each mesh.

usage: meshlab_distance.py A B SAMPLES   -> JSON {"a_to_b": {...}, "b_to_a": {...}}
with MeshLab's keys (RMS, mean, max, n_samples, diag_mesh_0/1)."""
import json
import sys

import pymeshlab


def main():
    a, b, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(a)
    ms.load_new_mesh(b)
    out = {}
    for key, s, t in (("a_to_b", 0, 1), ("b_to_a", 1, 0)):
        out[key] = ms.get_hausdorff_distance(sampledmesh=s, targetmesh=t, samplevert=True,
                                             sampleface=True, sampleedge=False, samplenum=n)
    print(json.dumps(out, default=float))


if __name__ == "__main__":
    main()
