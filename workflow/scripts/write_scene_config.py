"""Rules scene_config and deposition_config: a scene's physics (its `simulation:` block) as the JSON
the YADE scene reads, results/<study>/<scene>/scene.json (yade/FORMAT.md; its hash is the run files'
config_hash), or a shared deposition's (results/<study>/deposits/<id>/deposition.json)."""

import json

from granular.io.outputs import atomic_path
from granular.io.snakemake_job import start


def main(sm):
    log = start(sm)
    scene = dict(sm.params.simulation, name=sm.params.name)
    with atomic_path(sm.output[0]) as tmp, open(tmp, "w") as f:
        json.dump(scene, f, indent=1, sort_keys=True)
    log.info("wrote %s (%d keys)", sm.output[0], len(scene))


main(snakemake)
