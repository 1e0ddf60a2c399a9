"""yade -n -x -j1 tests/yade_edit_deposit.py <deposit .yade.gz> <out .yade.gz> <changes>: the same
deposit saved again by YADE, with the top-level keys of its saved state (O.tags["scene_state"],
yade/deposit.py) set to those of <changes> (a JSON object), or, with <changes> `not-json`, its saved
state replaced by text that is not JSON. A real deposit as another writer would leave it, not a mock."""

import json
import sys

from yade import O

source, out, changes = sys.argv[1], sys.argv[2], sys.argv[3]
O.load(source)
if changes == "not-json":
    O.tags["scene_state"] = O.tags["scene_state"][: len(O.tags["scene_state"]) // 2]
else:
    state = json.loads(O.tags["scene_state"])
    state.update(json.loads(changes))
    O.tags["scene_state"] = json.dumps(state)
O.save(out)
