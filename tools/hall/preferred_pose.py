#!/usr/bin/env python3
"""Where the preferred camera pose of a generated hall tour is legal, per height level.

  python3 tools/hall/preferred_pose.py GUIDE_CSV [make_hall.py options]

Rebuilds the hall from make_hall.py's options (the same seed, rows, ... as the tour was
generated with; --demo for the demo) and, for every step of GUIDE_CSV (tourgen plan's guide.csv
for that tour) inside an aisle's preference window, puts the camera at the window's preference
(l0, alpha0) and asks, at every height level: is the camera's body (a vertical cylinder of
radius 0.2 m from h - 0.2 to h + 0.2) clear of every box of the hall, and are both lines of
sight, to the guide's chest (1.3 m) and head (1.7 m), clear? Exact segment/box and
cylinder/box tests on the generator's own boxes (not the model's triangles, not a grid).

It prints, per level, on how many of those steps the preferred pose is legal: what a camera
that keeps to the preference could do at one height. It is the hall's promise measured (a
camera at 1.7 m seldom can, one at 2.5-3.5 m mostly can, one above the conveyor's underside
collides under it), not a plan. Standard library only.
"""

import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_hall  # noqa: E402

CAMERA_RADIUS = 0.2
SIGHT_POINTS = (1.3, 1.7)    # the guide's chest and head [m above the floor]


def hall_boxes(hall, length):
    """Every box of the hall (x0, y0, z0, x1, y1, z1), walls included."""
    boxes = []
    for r in hall['rows']:
        for kind, a, b, h, extra in r['items']:
            boxes += [bx[1:] for bx in make_hall.item_boxes(kind, a, b, h, extra, r['z0'], r['z1'])]
    row_zs = [(r['z0'] + r['z1']) / 2 for r in hall['rows']]
    for x, bottom in hall['conveyors']:
        boxes += [bx[1:] for bx in make_hall.conveyor_boxes(x, bottom, hall['width'], row_zs)]
    X, Z, T, H = length / 2, hall['width'] / 2, make_hall.WALL_T, make_hall.WALL_H
    boxes += [(-X - T, 0, -Z - T, X + T, H, -Z), (-X - T, 0, Z, X + T, H, Z + T),
              (-X - T, 0, -Z, -X, H, Z), (X, 0, -Z, X + T, H, Z)]
    return boxes


def segment_hits(p, q, b):
    """Does the segment p-q meet the closed box b (slab test)?"""
    t0, t1 = 0.0, 1.0
    for i in range(3):
        lo, hi, d = b[i], b[i + 3], q[i] - p[i]
        if abs(d) < 1e-12:
            if p[i] < lo or p[i] > hi:
                return False
            continue
        a, c = (lo - p[i]) / d, (hi - p[i]) / d
        t0, t1 = max(t0, min(a, c)), min(t1, max(a, c))
        if t0 > t1:
            return False
    return True


def body_hits(x, h, z, b):
    if h + CAMERA_RADIUS < b[1] or h - CAMERA_RADIUS > b[4]:
        return False
    dx, dz = max(b[0] - x, 0.0, x - b[3]), max(b[2] - z, 0.0, z - b[5])
    return dx * dx + dz * dz < CAMERA_RADIUS * CAMERA_RADIUS


def main(argv):
    if not argv or argv[0].startswith('-'):
        print(__doc__)
        return 2
    a = make_hall.parse_args(argv[1:])
    hall = make_hall.plan_hall(a.seed, a.rows, a.length, a.aisle, a.overhead)
    tour = make_hall.plan_tour(hall, a.length, a.aisle)
    boxes = hall_boxes(hall, a.length)
    lo, hi, step, _ = make_hall.LEVELS
    levels = [round(lo + k * step, 2) for k in range(int(round((hi - lo) / step)) + 1)]
    legal, body, steps = dict.fromkeys(levels, 0), dict.fromkeys(levels, 0), 0
    try:
        with open(argv[0], newline='') as f:
            rows = list(csv.DictReader(f))
        guide = [(float(r['t']), float(r['x']), float(r['z']), math.radians(float(r['heading']))) for r in rows]
    except (OSError, KeyError, ValueError, TypeError) as e:
        print('preferred_pose: %s: cannot read it as guide.csv (%s)' % (argv[0], e), file=sys.stderr)
        return 2
    for t, gx, gz, th in guide:
        t0, w = 0.0, None
        for win in tour['windows']:
            if t0 - 1e-9 <= t < win['to'] - 1e-9:
                w = win
            t0 = win['to']
        if w is None or w['alpha0'] == 0:      # a turn between aisles: no claim there
            continue
        steps += 1
        ang = th + math.pi + math.radians(w['alpha0'])   # map frame: u = x, v = -z
        cx, cz = gx + w['l0'] * math.cos(ang), gz - w['l0'] * math.sin(ang)
        for h in levels:
            hit = any(body_hits(cx, h, cz, b) for b in boxes)
            seen = all(not any(segment_hits((cx, h, cz), (gx, y, gz), b) for b in boxes) for y in SIGHT_POINTS)
            body[h] += hit
            legal[h] += (not hit) and seen
    print('preferred pose (l0, alpha0) on %d aisle steps of %s:' % (steps, argv[0]))
    for h in levels:
        print('  h %.1f m: legal on %3d (%5.1f %%), the body collides on %d'
              % (h, legal[h], 100.0 * legal[h] / max(1, steps), body[h]))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
