"""Run by tests/test_soft_deposition.py as: yade -n -x -j1 tests/yade_stiffen_probe.py <scene .json> <out .json>

Deposits the scene's packing with the scene's own stages (deposition at f·E, then `stiffen` to rest,
frictionless) and reads back from YADE what the stiffening must have left: every real contact's k_n,
k_s and every material's Young's modulus, O.dt, and the overlaps. The test compares them with the
closed forms of YADE's Ip2_FrictMat_FrictMat_FrictPhys at E (grain-grain k_n = 2E R1R2/(R1+R2), wall
k_n = E r, k_s = k_n · k_s/k_n), computed in the test from the radii written here."""

import json
import sys

import measure
import scene_config
import stages

from yade import O

cfg, _ = scene_config.load(sys.argv[1])
scene = stages.RunState(cfg, 1)
stages.build(scene)
dt_deposition = O.dt
stages.deposition(scene)
stages.stiffen(scene, to_rest=True)
contacts = []
for inter in O.interactions:
    if inter.isReal:
        contacts.append(
            {
                "r1": scene.radius.get(inter.id1),
                "r2": scene.radius.get(inter.id2),
                "kn": inter.phys.kn,
                "ks": inter.phys.ks,
                "overlap": inter.geom.penetrationDepth,
            }
        )
state = measure.sample(scene)
out = {
    "dt_deposition": dt_deposition,
    "dt": O.dt,
    "young": [m.young for m in O.materials],
    "contacts": contacts,
    "unbalanced_force": state["unbalanced_force"],
    "ke_ratio": state["ke_ratio"],
    "stages": scene.records,
}
json.dump(out, open(sys.argv[2], "w"))
