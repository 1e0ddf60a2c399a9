"""Run by tests/test_continuum.py as: yade -n -x -j1 tests/yade_handmade_contacts.py <in .json> <out .json>

A hand-made YADE configuration with known contact forces: disks (and optionally a floor wall) placed
with prescribed overlaps, the scene's own contact law (FrictMat, Ip2_FrictMat_FrictMat_FrictPhys,
Law2_ScGeom_FrictPhys_CundallStrack), and no integrator: one O.step() of ForceResetter + collider +
InteractionLoop computes every contact force on the placed geometry (F = k_n·δ along the normal; the
shear force is 0 at the first step), nothing moves. Then yade/measure.final(), the run file's
extraction, measures it. Input: {"young": E, "poisson": k_s/k_n, "grains": [[x, z, r], ...],
"floor": true|false}. Output: measure.final's stress, n_contacts, x, h, r and reactions."""

import json
import sys
from types import SimpleNamespace

import disks
import measure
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
)

from yade import O, utils

spec = json.load(open(sys.argv[1]))
mat = O.materials.append(FrictMat(young=spec["young"], poisson=spec["poisson"], density=2600.0, frictionAngle=0.5))
boundary = {}
if spec.get("floor"):
    boundary["floor"] = O.bodies.append(utils.wall((0, 0, 0), axis=2, material=mat))
grain_ids, radius = [], {}
for x, z, r in spec["grains"]:
    body = utils.sphere((x, 0, z), r, material=mat)
    disks.set_disk_mass(body, r, 2600.0)
    bid = O.bodies.append(body)
    grain_ids.append(bid)
    radius[bid] = r
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()], verletDist=0),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()],
        [Ip2_FrictMat_FrictMat_FrictPhys()],
        [Law2_ScGeom_FrictPhys_CundallStrack()],
    ),
]
O.dt = 1e-6
O.step()
moved = max((O.bodies[b].state.pos - O.bodies[b].state.refPos).norm() for b in grain_ids)
arrays, sums = measure.final(SimpleNamespace(grain_ids=grain_ids, radius=radius, boundary_ids=boundary))
json.dump(
    {
        "stress": arrays["stress"].tolist(),
        "n_contacts": arrays["n_contacts"].tolist(),
        "x": arrays["x"].tolist(),
        "h": arrays["h"].tolist(),
        "r": arrays["r"].tolist(),
        "reactions": sums["reactions"],
        "moved": moved,
        "n_interactions": O.interactions.countReal(),
    },
    open(sys.argv[2], "w"),
)
