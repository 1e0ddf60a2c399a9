"""Run by tests/test_measure_yade.py as: yade -n -x -j1 tests/yade_stress_vs_bodystress.py <scene config .json> <seed> <out .json>

Builds and settles a real packing through yade/stages.py (the scene's own build and deposition), then
compares the per-grain extensive stress of yade/measure.final with YADE's own
utils.bodyStressTensors() (an implementation that shares no code with measure.py):
    bodyStressTensors()[i] = (1/V) Σ_c F_c ⊗ (x_c − x_i),   V = 4/3 π r³ (the sphere volume, even in 2D),
F on body i, first index the force, compression negative. So Σ^m = −(V · bodyStressTensors()[i])ᵀ
restricted to (x, z). Writes the max relative difference (over grains, relative to the largest
|Σ| entry of the packing) and a few facts the test checks (n grains, n contacts, max |Σ|)."""

import json
import math
import sys

import measure
import numpy as np
import scene_config
import stages

from yade import O, utils

cfg, raw = scene_config.load(sys.argv[1])
seed, out = int(sys.argv[2]), sys.argv[3]
scene = stages.RunState(cfg, seed)
stages.build(scene)
stages.deposition(scene)
arrays, sums = measure.final(scene)
ours = arrays["stress"]
theirs = utils.bodyStressTensors()
yade_sigma = np.empty_like(ours)
for k, bid in enumerate(scene.grain_ids):
    r = scene.radius[bid]
    t = theirs[bid] * (4.0 / 3.0 * math.pi * r**3)
    full = np.array([[t[i, j] for j in range(3)] for i in range(3)])
    yade_sigma[k] = -full[np.ix_([0, 2], [0, 2])].T
scale = float(np.abs(ours).max())
diff = float(np.abs(ours - yade_sigma).max())
# what the y components hold (they must be 0 in a 2D scene, else the 2D restriction loses something)
off_plane = max(
    abs(theirs[b][i, j]) * 4.0 / 3.0 * math.pi * scene.radius[b] ** 3
    for b in scene.grain_ids
    for i in range(3)
    for j in range(3)
    if 1 in (i, j)
)
# the contacts carry tangential forces too (friction 30°), so the check covers measure.py's shear part
shear = max(i.phys.shearForce.norm() for i in O.interactions if i.isReal)
normal = max(i.phys.normalForce.norm() for i in O.interactions if i.isReal)
with open(out, "w") as f:
    json.dump(
        {
            "n_grains": len(scene.grain_ids),
            "n_contacts": int(arrays["n_contacts"].sum()),
            "max_abs_sigma": scale,
            "max_abs_diff": diff,
            "max_rel_diff": diff / scale,
            "max_off_plane": float(off_plane),
            "max_shear_over_max_normal": shear / normal,
            "iter": O.iter,
            "unbalanced_force": utils.unbalancedForce(),
        },
        f,
    )
