#!/usr/bin/env python3
"""A 700 m x 700 m plant for the plant-scale benchmark (issue 21): a floor, outer walls
with two gates, and 6,000 machines and racks (VRML97 Boxes, 1.5-9 m across, 1-7 m high)
in 30 x 30 blocks separated by 6 m aisles, plus a tour through 6 stops at aisle crossings
far apart (about 1.7 km). Deterministic (seed 20261218).

  python3 tools/bench/make_plant.py OUT_DIR     # writes OUT_DIR/plant.wrl and OUT_DIR/plant.yaml

tools/bench/plant.sh generates it and times `tourgen plan` on it (make bench).
"""
import os
import random
import sys

SIZE_M = 700.0       # the plant's side
BLOCKS = 30          # blocks per side
AISLE_M = 6.0        # between blocks
BOXES = 6000
SEED = 20261218


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    rng = random.Random(SEED)
    half = SIZE_M / 2
    pitch = SIZE_M / BLOCKS  # 23.3 m: a block of 17.3 m and an aisle
    block = pitch - AISLE_M
    lines = ["#VRML V2.0 utf8",
             "# A generated 700 m x 700 m plant (tools/bench/make_plant.py, seed %d): %d boxes in %d x %d blocks"
             % (SEED, BOXES, BLOCKS, BLOCKS),
             "DirectionalLight { direction -0.4 -1 -0.3 intensity 0.8 }",
             "DEF Floor Transform { translation 0 -0.05 0 children Shape { appearance Appearance { material "
             "Material { diffuseColor 0.6 0.6 0.6 } } geometry Box { size %g 0.1 %g } } }" % (SIZE_M + 2, SIZE_M + 2)]
    # Outer walls, 0.3 m thick and 6 m high, with a 10 m gate in the south and north walls.
    def wall(name, x, z, sx, sz):
        lines.append("DEF %s Transform { translation %g 3 %g children Shape { appearance Appearance { material "
                     "Material { diffuseColor 0.8 0.8 0.75 } } geometry Box { size %g 6 %g } } }" % (name, x, z, sx, sz))
    gate = 10.0
    side = (SIZE_M - gate) / 2
    for name, z in (("Wall_South", half), ("Wall_North", -half)):
        wall(name + "_W", -half + side / 2, z, side, 0.3)
        wall(name + "_E", half - side / 2, z, side, 0.3)
    wall("Wall_West", -half, 0, 0.3, SIZE_M)
    wall("Wall_East", half, 0, 0.3, SIZE_M)
    # Boxes: each block gets its share; inside its block, clear of the aisles.
    per_block = [BOXES // (BLOCKS * BLOCKS)] * (BLOCKS * BLOCKS)
    for k in range(BOXES - sum(per_block)):
        per_block[rng.randrange(len(per_block))] += 1
    n = 0
    for bi in range(BLOCKS):
        for bj in range(BLOCKS):
            x0 = -half + bi * pitch + AISLE_M / 2
            z0 = -half + bj * pitch + AISLE_M / 2
            for _ in range(per_block[bi * BLOCKS + bj]):
                sx, sz = rng.uniform(1.5, min(9.0, block)), rng.uniform(1.5, min(9.0, block))
                h = rng.uniform(1.0, 7.0)
                x = rng.uniform(x0 + sx / 2, x0 + block - sx / 2)
                z = rng.uniform(z0 + sz / 2, z0 + block - sz / 2)
                c = (rng.uniform(0.2, 0.9), rng.uniform(0.2, 0.9), rng.uniform(0.2, 0.9))
                lines.append("DEF Machine_%d Transform { translation %.3f %.3f %.3f children Shape { appearance "
                             "Appearance { material Material { diffuseColor %.2f %.2f %.2f } } geometry Box "
                             "{ size %.3f %.3f %.3f } } }" % (n, x, h / 2, z, c[0], c[1], c[2], sx, h, sz))
                n += 1
    with open(os.path.join(out, "plant.wrl"), "w") as f:
        f.write("\n".join(lines) + "\n")

    # The tour: from the south gate through 6 aisle crossings far apart.
    def crossing(i, j):  # the centre of the aisle crossing before block (i, j)
        return (-half + i * pitch, -half + j * pitch)
    stops = [crossing(15, 27), crossing(3, 24), crossing(4, 5), crossing(15, 3), crossing(27, 6), crossing(26, 25)]
    tour = ["# The plant-scale benchmark's tour (tools/bench/make_plant.py, seed %d)" % SEED,
            "name: plant",
            "model: plant.wrl",
            "time_step: 0.1",
            "layout:",
            "  cell: 0.1",
            "guide:",
            "  speed: 1.5",
            "  start: {position: [0, %g], heading: 90}" % (half - 3),
            "  stops:"]
    for k, (x, z) in enumerate(stops):
        tour.append("    - {position: [%g, %g], dwell: 3, label: \"Crossing %d\"}" % (round(x, 2), round(z, 2), k + 1))
    with open(os.path.join(out, "plant.yaml"), "w") as f:
        f.write("\n".join(tour) + "\n")
    print("wrote %s/plant.wrl (%d boxes) and %s/plant.yaml (%d stops)" % (out, n, out, len(stops)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
