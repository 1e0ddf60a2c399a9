"""yade -n -x -j1 tests/yade_deposit_state.py <deposit .yade.gz> <out .json>: what a saved deposit
holds (yade/deposit.py), read with YADE itself: the step, the simulated time, every body's position
and velocity, and the scene state's records and pre-load arrays (tests/test_rest_chain.py)."""

import json
import sys

from yade import O

O.load(sys.argv[1])
state = json.loads(O.tags["scene_state"])
bodies = [[*b.state.pos, *b.state.vel] for b in O.bodies]
out = {
    "iter": O.iter,
    "time": O.time,
    "bodies": bodies,
    "records": state["records"],
    "preload_arrays": state["preload_arrays"],
    "deposition_hash": state["deposition_hash"],
}
with open(sys.argv[2], "w") as handle:
    json.dump(out, handle)
sys.exit(0)
