#!/usr/bin/env python3
"""A recorded drag for the demo tour (tours/factory-demo-drag.csv): rows t,dl,dalpha, one per
0.1 s step while the mouse is held, in the paper's terms (§5: the horizontal drag changes the
view distance l, the vertical drag the tracking angle alpha), one CT'' step per execution step
(0.1 m, 3 deg). Four pushes as in the paper's Figure 6 (alpha up, alpha down, l up, l down),
then 30 s of a noisy drag as in its Figure 7 (seeded).

    python3 tools/online/make_drag.py > tours/factory-demo-drag.csv
"""
import random

DT = 0.1
rows = []


def push(t0, t1, dl, dalpha):
    k = round(t0 / DT)
    while k * DT < t1 - 1e-9:
        rows.append((k * DT, dl, dalpha))
        k += 1


push(10, 14, 0.0, 3.0)    # alpha up
push(20, 24, 0.0, -3.0)   # alpha down
push(30, 34, 0.1, 0.0)    # l up
push(40, 44, -0.1, 0.0)   # l down
rng = random.Random(20261215)
dl, da = 0, 0
k = round(55 / DT)
while k * DT < 85 - 1e-9:
    if rng.random() > 0.7:  # the hand changes direction now and then
        dl, da = rng.choice((-1, 0, 1)), rng.choice((-1, 0, 1))
    if dl or da:
        rows.append((k * DT, 0.1 * dl, 3.0 * da))
    k += 1

print("# A recorded drag for tours/factory-demo.yaml (tools/online/make_drag.py): t [s], dl [m per step], dalpha [deg per step]")
print("t,dl,dalpha")
for t, a, b in rows:
    print(f"{t:.1f},{a:.2f},{b:.1f}")
