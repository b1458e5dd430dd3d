#!/usr/bin/env python3
"""Writes scenes/meshes/waterfall.obj: the ground with a plunge pool, a ledge and three rocks
(subdivided icosahedra squashed into boulders) in the pool, the world of scenes/waterfall.json. Run it again to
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

# The ground at y = 0.30, with a plunge pool under the fall: its rim at x 0.42..1.55,
# z 0.03..0.77, steep banks (70 degrees) down to its bed at y = 0.03, 0.1 m inside the rim.
G, BED = 0.30, 0.03
rim = (0.42, 1.55, 0.03, 0.77)
bed = (0.52, 1.45, 0.13, 0.67)
X0, X1, Z0, Z1 = rim
x0, x1, z0, z1 = bed
quad((0, G, 0), (1.6, G, 0), (1.6, G, Z0), (0, G, Z0))          # in front of the pool (low z)
quad((0, G, Z1), (1.6, G, Z1), (1.6, G, 0.8), (0, G, 0.8))      # behind it
quad((0, G, Z0), (X0, G, Z0), (X0, G, Z1), (0, G, Z1))          # under the ledge, up to the pool
quad((X1, G, Z0), (1.6, G, Z0), (1.6, G, Z1), (X1, G, Z1))      # beyond it
quad((x0, BED, z0), (x1, BED, z0), (x1, BED, z1), (x0, BED, z1))  # the bed
quad((X0, G, Z0), (X1, G, Z0), (x1, BED, z0), (x0, BED, z0))    # the banks: front,
quad((x0, BED, z1), (x1, BED, z1), (X1, G, Z1), (X0, G, Z1))    # back,
quad((X0, G, Z0), (x0, BED, z0), (x0, BED, z1), (X0, G, Z1))    # ledge side,
quad((x1, BED, z0), (X1, G, Z0), (X1, G, Z1), (x1, BED, z1))    # far side
# The ledge: x 0..0.4, top at y = 0.9, with its front face.
quad((0, 0.9, 0), (0.4, 0.9, 0), (0.4, 0.9, 0.8), (0, 0.9, 0.8))
quad((0.4, G, 0), (0.4, 0.9, 0), (0.4, 0.9, 0.8), (0.4, G, 0.8))
# Boulders in the pool, the first under the fall.
icosphere((0.70, 0.05, 0.36), (0.10, 0.14, 0.12))
icosphere((0.85, 0.05, 0.25), (0.12, 0.09, 0.10))
icosphere((0.95, 0.05, 0.58), (0.09, 0.11, 0.09))

out = os.path.join(os.path.dirname(__file__), "..", "scenes", "meshes", "waterfall.obj")
with open(out, "w") as fh:
    fh.write("# scenes/meshes/waterfall.obj: written by scripts/make_waterfall_mesh.py\n")
    for p in verts:
        fh.write("v %.6f %.6f %.6f\n" % p)
    for a, b, c in faces:
        fh.write("f %d %d %d\n" % (a, b, c))
