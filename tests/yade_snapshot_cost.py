"""The CPU cost of one snapshot frame (yade/snapshots.py `frame`) against one step, on a real YADE
scene of 5000 disks in contact (a hexagonal stack on a floor, about 2.5 contacts per disk as in a
deposited packing; the engines of yade/stages.py): bench/RESULTS.md, "Snapshots".

    PYTHONPATH=yade yade -n -x -j1 tests/yade_snapshot_cost.py <out .json>
"""

import json
import sys
import time
from types import SimpleNamespace

import snapshots
from yade.wrapper import (
    Bo1_Sphere_Aabb,
    Bo1_Wall_Aabb,
    ForceResetter,
    FrictMat,
    Ig2_Sphere_Sphere_ScGeom,
    Ig2_Wall_Sphere_ScGeom,
    InsertionSortCollider,
    InteractionLoop,
    Ip2_FrictMat_FrictMat_FrictPhys,
    Law2_ScGeom_FrictPhys_CundallStrack,
    NewtonIntegrator,
)

from yade import O, utils

R, COLUMNS, N = 0.005, 100, 5000
mat = O.materials.append(FrictMat(young=1e10, poisson=0.5, density=2600, frictionAngle=0.5))
O.bodies.append(utils.wall((0, 0, 0), axis=2, material=mat))
ids = []
for k in range(N):  # rows 0.8655·2R apart (just below hexagonal touching): six neighbours in contact
    i, j = k % COLUMNS, k // COLUMNS
    x = (i - COLUMNS / 2) * 2 * R * 0.999 + (R if j % 2 else 0)
    ids.append(O.bodies.append(utils.sphere((x, 0, R + j * 2 * R * 0.8655), R, material=mat)))
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()]),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()],
        [Ip2_FrictMat_FrictMat_FrictPhys()],
        [Law2_ScGeom_FrictPhys_CundallStrack()],
    ),
    NewtonIntegrator(gravity=(0, 0, -9.81), damping=0.2),
]
O.dt = 0.5 * utils.PWaveTimeStep()
for _ in range(50):
    O.step()
scene = SimpleNamespace(grain_ids=ids, radius={i: R for i in ids}, footing=None)
cpu0 = time.process_time()
for _ in range(200):
    O.step()
step = (time.process_time() - cpu0) / 200
contacts = O.interactions.countReal()  # what a frame loops over, with the grains
cpu0 = time.process_time()
for _ in range(20):
    snapshots.frame(scene, "footing", "footing")
frame = (time.process_time() - cpu0) / 20
out = {"grains": N, "contacts": contacts, "step_cpu_s": step, "frame_cpu_s": frame}
with open(sys.argv[1], "w") as handle:
    json.dump(out, handle)
print("[probe]", out, flush=True)
