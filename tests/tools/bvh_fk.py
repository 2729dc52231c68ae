#!/usr/bin/env python3
"""Independent BVH forward kinematics for p25's FK test (pure Python, no numpy).

Usage: bvh_fk.py FILE.bvh > positions.txt
Prints one line per frame: the world position (x y z) of every joint in file order, computed
as world_pos(j) = world_pos(parent) + R_world(parent) * (offset(j) + position channels) and
R_world(j) = R_world(parent) * R_1 * R_2 * ... (rotation channels in file order, degrees).
Written from the BVH format description only; it shares no code with p25's C++ reader.
"""
import math
import sys


def rot(axis, deg):
    a = math.radians(deg)
    c, s = math.cos(a), math.sin(a)
    if axis == 'X':
        return ((1.0, 0.0, 0.0), (0.0, c, -s), (0.0, s, c))
    if axis == 'Y':
        return ((c, 0.0, s), (0.0, 1.0, 0.0), (-s, 0.0, c))
    return ((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0))


def mul(a, b):
    return tuple(tuple(sum(a[r][k] * b[k][c] for k in range(3)) for c in range(3))
                 for r in range(3))


def apply(m, v):
    return tuple(m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2] for r in range(3))


IDENT = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def main():
    text = open(sys.argv[1], encoding='utf-8', errors='replace').read()
    head, _, motion = text.partition('MOTION')
    tokens = head.split()
    joints = []  # dicts: parent, offset, channels
    stack = []
    i = 0
    in_end = False
    while i < len(tokens):
        t = tokens[i]
        if t in ('ROOT', 'JOINT'):
            joints.append({'parent': stack[-1] if stack else -1, 'offset': None, 'channels': []})
            i += 2
            continue
        if t == 'End':
            in_end = True
            i += 2
            continue
        if t == '{':
            if in_end:
                stack.append(None)
            else:
                stack.append(len(joints) - 1)
            in_end = False
        elif t == '}':
            stack.pop()
        elif t == 'OFFSET':
            vals = tuple(float(x) for x in tokens[i + 1:i + 4])
            if stack[-1] is not None:
                joints[stack[-1]]['offset'] = vals
            i += 4
            continue
        elif t == 'CHANNELS':
            n = int(tokens[i + 1])
            joints[stack[-1]]['channels'] = tokens[i + 2:i + 2 + n]
            i += 2 + n
            continue
        i += 1
    lines = motion.strip().splitlines()
    frames = int(lines[0].split(':')[1])
    data = [l for l in lines[2:] if l.strip()]
    assert len(data) == frames, (len(data), frames)
    out = sys.stdout
    for line in data:
        vals = [float(x) for x in line.split()]
        k = 0
        wpos = []
        wrot = []
        parts = []
        for j in joints:
            local = list(j['offset'])
            r = IDENT
            for ch in j['channels']:
                v = vals[k]
                k += 1
                if ch.endswith('position'):
                    local['XYZ'.index(ch[0])] += v
                elif ch.endswith('rotation'):
                    r = mul(r, rot(ch[0], v))
            p = j['parent']
            if p < 0:
                pos, rw = tuple(local), r
            else:
                d = apply(wrot[p], local)
                pos = (wpos[p][0] + d[0], wpos[p][1] + d[1], wpos[p][2] + d[2])
                rw = mul(wrot[p], r)
            wpos.append(pos)
            wrot.append(rw)
            parts.extend('%.17g' % c for c in pos)
        out.write(' '.join(parts) + '\n')


if __name__ == '__main__':
    main()
