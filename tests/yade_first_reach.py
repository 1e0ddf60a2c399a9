"""Run by tests/test_first_reach.py as: yade -n -x -j1 tests/yade_first_reach.py <scene config .json> <seed> <out .json>

A Case 2 scene with `loading.approach: until_force`, run through the scene's own stages, with a
PyRunner appended at the end of YADE's engine list that records the vertical force on the footing
(YADE's O.forces, after the interaction loop of every step) independently of footing.py. Writes that
history (and the floor's vertical force), the footing summary footing.py recorded, the permanent
force YADE holds on a freed footing, and the kinetic energy recomputed from the bodies'
velocities (½ m v² + ½ I ω², dynamic bodies) beside the one the footing recorded at the stop."""

import builtins
import json
import sys

import footing
import scene_config
import stages
from yade.wrapper import Box, PyRunner

from yade import O

cfg, raw = scene_config.load(sys.argv[1])
seed, out = int(sys.argv[2]), sys.argv[3]
scene = stages.RunState(cfg, seed)
stages.build(scene)
stages.deposition(scene)
stages.friction_switch(scene)
builtins.first_reach_history = []
builtins.floor_history = []  # (iter, time, vertical force on the floor) after every step
builtins.first_reach_box = Box
builtins.floor_id = scene.boundary_ids["floor"]
O.engines = O.engines + [
    PyRunner(
        iterPeriod=1,
        command=(
            "import builtins\n"
            "from yade import O\n"
            "b = O.bodies[len(O.bodies) - 1]\n"
            "if isinstance(b.shape, builtins.first_reach_box):\n"
            "    builtins.first_reach_history.append((O.iter, O.forces.f(b.id)[2], b.state.pos[2]))\n"
            "    builtins.floor_history.append((O.iter, O.time, O.forces.f(builtins.floor_id)[2]))\n"
        ),
    )
]
footing.footing_stage(scene)
translational = rotational = 0.0
for b in O.bodies:
    if b.dynamic:
        v, w, inertia = b.state.vel, b.state.angVel, b.state.inertia
        translational += 0.5 * b.state.mass * v.dot(v)
        rotational += 0.5 * sum(inertia[k] * w[k] ** 2 for k in range(3))
with open(out, "w") as handle:
    json.dump(
        {
            "history": builtins.first_reach_history,
            "summary": scene.footing.summary(),
            "stages": scene.records,
            "final_iter": O.iter,
            "ke_translational": translational,
            "ke_rotational": rotational,
            "floor_history": builtins.floor_history,
            "final_time": O.time,
            "dt": O.dt,
            "footing_mass": O.bodies[scene.footing.id].state.mass,
            "applied_force": list(O.forces.permF(scene.footing.id)) if scene.footing.dynamic else None,
        },
        handle,
    )
sys.exit(0)
