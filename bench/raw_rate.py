"""YADE's raw rate on a dense packing: rebuild a settled run file's disks (same materials, disk
masses, engines as yade/scene.py) and run `steps` steps in one O.run with no Python checks.
Usage: bench/yade bench/raw_rate.py <scene.json> <run.npz> <steps>   (prints one JSON line)"""

import json
import math
import sys
import time

import disks
import numpy as np
import scene_config
import stages
from yade.wrapper import FrictMat

from yade import O, utils

cfg, _ = scene_config.load(sys.argv[1])
data = np.load(sys.argv[2], allow_pickle=False)
steps = int(sys.argv[3])
scene = stages.RunState(cfg, 0)
mat = dict(
    young=cfg["young_modulus"],
    poisson=cfg["stiffness_ratio"],
    density=cfg["density"],
    frictionAngle=math.radians(cfg["deposition"]["friction_deg"]),
)
gm = O.materials.append(FrictMat(label="grains", **mat))
wm = O.materials.append(FrictMat(label="walls", **mat))
half = cfg["box_width"] / 2
for c, ax in (((0, 0, 0), 2), ((-half, 0, 0), 0), ((half, 0, 0), 0)):
    O.bodies.append(utils.wall(c, axis=ax, material=wm))
for x, h, r in zip(data["x"], data["h"], data["r"], strict=True):
    b = utils.sphere((float(x), 0, float(h)), float(r), material=gm)
    disks.set_disk_mass(b, float(r), cfg["density"])
    O.bodies.append(b)
O.dt = disks.time_step(cfg, data["r"])
O.engines = stages.engines(scene)
O.run(200, True)  # contacts form, collider settles
cpu0, wall0 = time.process_time(), time.perf_counter()
O.run(steps, True)
cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
n = len(data["x"])
print(
    json.dumps(
        {
            "n": n,
            "steps": steps,
            "cpu_s": cpu,
            "wall_s": wall,
            "particle_steps_per_cpu_s": n * steps / cpu,
            "contacts": O.interactions.countReal(),
        }
    ),
    flush=True,
)
