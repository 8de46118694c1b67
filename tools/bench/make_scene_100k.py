#!/usr/bin/env python3
"""A 100k-triangle VRML97 benchmark scene (issue 6): 400 shaded blobs (spheres of
16 x 8 segments, 256 triangles each, as IndexedFaceSets) on a 40 x 40 m floor, two
lights and a viewpoint at 1.7 m looking across the hall. Deterministic (seed 20261212).

  python3 tools/bench/make_scene_100k.py OUT.wrl

The renderer benchmark (build/release/bench/bench_render) renders it from the
viewpoint; view3dscene renders the same file for the reference (docs/performance.md).
"""
import math
import random
import sys


def sphere(cx, cy, cz, r, seg=16, rings=8):
    pts, faces = [], []
    for i in range(rings + 1):
        th = math.pi * i / rings
        for j in range(seg):
            ph = 2 * math.pi * j / seg
            pts.append((cx + r * math.sin(th) * math.cos(ph), cy + r * math.cos(th), cz + r * math.sin(th) * math.sin(ph)))
    for i in range(rings):
        for j in range(seg):
            a, b = i * seg + j, i * seg + (j + 1) % seg
            c, d = a + seg, b + seg
            faces.append((a, b, d))
            faces.append((a, d, c))
    return pts, faces


def main():
    out = sys.argv[1]
    rng = random.Random(20261212)
    lines = ["#VRML V2.0 utf8",
             "# 100k-triangle benchmark scene: 400 blobs x 256 triangles + floor (tools/bench/make_scene_100k.py)",
             "Background { skyColor [ 0.7 0.75 0.8 ] }",
             "DEF Start Viewpoint { position -19 1.7 19 orientation 0 1 0 -0.785 fieldOfView 0.9 description \"start\" }",
             "DirectionalLight { direction -0.4 -1 -0.3 intensity 0.7 }",
             "PointLight { location 0 8 0 radius 40 intensity 0.5 }",
             "DEF Floor Shape { appearance Appearance { material Material { diffuseColor 0.6 0.6 0.55 } } "
             "geometry IndexedFaceSet { coord Coordinate { point [ -20 0 -20, 20 0 -20, 20 0 20, -20 0 20 ] } "
             "coordIndex [ 0 3 2 -1 0 2 1 -1 ] } }"]
    for k in range(400):
        x, z = -18 + 1.8 * (k % 20) + rng.uniform(-0.3, 0.3), -18 + 1.8 * (k // 20) + rng.uniform(-0.3, 0.3)
        r = rng.uniform(0.3, 0.7)
        pts, faces = sphere(x, r, z, r)
        col = " ".join("%.3f" % rng.uniform(0.2, 0.9) for _ in range(3))
        lines.append("DEF Blob_%d Shape { appearance Appearance { material Material { diffuseColor %s specularColor 0.3 0.3 0.3 shininess 0.3 } } "
                     "geometry IndexedFaceSet { creaseAngle 3 coord Coordinate { point [ %s ] } coordIndex [ %s ] } }"
                     % (k, col, ", ".join("%.4f %.4f %.4f" % p for p in pts), " ".join("%d %d %d -1" % f for f in faces)))
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
