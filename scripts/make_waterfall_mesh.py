#!/usr/bin/env python3
"""Writes scenes/meshes/waterfall.obj: a ground plane, a ledge and three rocks (subdivided
icosahedra squashed into boulders), the world of scenes/waterfall.json. Run it again to
regenerate the file; it is plain text so that it can be read and diffed."""
import math, os

verts, faces = [], []

def quad(a, b, c, d):
    base = len(verts)
    verts.extend([a, b, c, d])
    faces.append((base + 1, base + 2, base + 3))
    faces.append((base + 1, base + 3, base + 4))

def icosphere(center, radii, subdivisions=2):
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
         (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6),
         (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10),
         (8, 6, 7), (9, 8, 1)]
    v = [tuple(c / math.sqrt(sum(x * x for x in p)) for c in p) for p in v]
    for _ in range(subdivisions):
        cache, nf = {}, []
        def mid(i, j):
            key = (min(i, j), max(i, j))
            if key not in cache:
                p = [(a + b) / 2 for a, b in zip(v[i], v[j])]
                n = math.sqrt(sum(x * x for x in p))
                v.append(tuple(x / n for x in p))
                cache[key] = len(v) - 1
            return cache[key]
        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            nf += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = nf
    base = len(verts)
    for p in v:
        verts.append(tuple(center[k] + radii[k] * p[k] for k in range(3)))
    faces.extend((base + a + 1, base + b + 1, base + c + 1) for a, b, c in f)

# Ground at y = 0.05 over the whole domain (x 0..1.6, z 0..0.8).
quad((0, 0.05, 0), (1.6, 0.05, 0), (1.6, 0.05, 0.8), (0, 0.05, 0.8))
# The ledge: x 0..0.4, top at y = 0.9, with its front face.
quad((0, 0.9, 0), (0.4, 0.9, 0), (0.4, 0.9, 0.8), (0, 0.9, 0.8))
quad((0.4, 0.05, 0), (0.4, 0.9, 0), (0.4, 0.9, 0.8), (0.4, 0.05, 0.8))
# Boulders under the fall.
icosphere((0.62, 0.05, 0.40), (0.10, 0.14, 0.12))
icosphere((0.85, 0.05, 0.25), (0.12, 0.09, 0.10))
icosphere((0.95, 0.05, 0.58), (0.09, 0.11, 0.09))

out = os.path.join(os.path.dirname(__file__), "..", "scenes", "meshes", "waterfall.obj")
with open(out, "w") as fh:
    fh.write("# scenes/meshes/waterfall.obj: written by scripts/make_waterfall_mesh.py\n")
    for p in verts:
        fh.write("v %.6f %.6f %.6f\n" % p)
    for a, b, c in faces:
        fh.write("f %d %d %d\n" % (a, b, c))
