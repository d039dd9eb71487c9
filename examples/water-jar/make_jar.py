#!/usr/bin/env python3
"""Writes jar.ply: the glass of a cylindrical jar (open at the top) as one
closed, outward-wound triangle mesh with vertex normals, by revolving its
cross-section: bottom, outer wall, rim, inner wall, inner bottom. Each flat
part keeps its own normal up to 0.5 mm from a corner; only the corner rings
average two. Usage: make_jar.py [outer_radius wall height bottom segments]"""
import math
import sys

R, wall, H, bottom, n = 60.0, 5.0, 200.0, 5.0, 256
if len(sys.argv) == 6:
    R, wall, H, bottom = map(float, sys.argv[1:5])
    n = int(sys.argv[5])
r, e = R - wall, 0.5

# (rho, z, normal_rho, normal_z) along the cross-section, from the outer
# bottom's centre to the inner bottom's centre.
down, out, up, inward = (0, -1), (1, 0), (0, 1), (-1, 0)
corner = lambda a, b: tuple(x / math.hypot(a[0] + b[0], a[1] + b[1]) for x in (a[0] + b[0], a[1] + b[1]))
profile = [
    (0, 0, *down), (R - e, 0, *down), (R, 0, *corner(down, out)), (R, e, *out), (R, H - e, *out),
    (R, H, *corner(out, up)), (R - e, H, *up), (r + e, H, *up), (r, H, *corner(up, inward)), (r, H - e, *inward),
    (r, bottom + e, *inward), (r, bottom, *corner(inward, up)), (r - e, bottom, *up), (0, bottom, *up),
]
V, N, F = [], [], []
rings = []
for rho, z, nr, nz in profile:
    if rho == 0:
        rings.append([len(V)] * n)
        V.append((0.0, 0.0, z))
        N.append((0.0, 0.0, nz))
        continue
    ring = []
    for k in range(n):
        a = 2 * math.pi * k / n
        c, s = math.cos(a), math.sin(a)
        ring.append(len(V))
        V.append((rho * c, rho * s, z))
        N.append((nr * c, nr * s, nz))
    rings.append(ring)
# The normal is phi x (next profile point - this one): outward throughout.
for lo, hi in zip(rings, rings[1:]):
    for k in range(n):
        a, b, c, d = lo[k], lo[(k + 1) % n], hi[k], hi[(k + 1) % n]
        if a != b:
            F.append((a, b, d))
        if c != d:
            F.append((a, d, c))
with open("jar.ply", "w") as f:
    f.write("ply\nformat ascii 1.0\ncomment glass jar, written by make_jar.py\n")
    f.write(f"element vertex {len(V)}\nproperty float x\nproperty float y\nproperty float z\n")
    f.write("property float nx\nproperty float ny\nproperty float nz\n")
    f.write(f"element face {len(F)}\nproperty list uchar int vertex_indices\nend_header\n")
    for p, q in zip(V, N):
        f.write("%.9g %.9g %.9g %.6f %.6f %.6f\n" % (p + q))
    for t in F:
        f.write("3 %d %d %d\n" % t)
