"""yade -n -x -j1 tests/yade_old_deposit.py <deposit .yade.gz> <out .yade.gz>: the same deposit as a
scene before run-file format 3 saved it, i.e. without the velocities and contacts in its pre-load
record (O.tags["scene_state"], yade/deposit.py)."""

import json
import sys

from yade import O

source, out = sys.argv[1], sys.argv[2]
O.load(source)
state = json.loads(O.tags["scene_state"])
for key in ("velocity", "contact_id", "contact_point", "contact_normal_force", "contact_shear_force"):
    del state["preload_arrays"][key]
O.tags["scene_state"] = json.dumps(state)
O.save(out)
