"""Rule extract: one run file → its JSON extract (workflow/DATASET.md), written atomically."""

import json

from granular.io.outputs import atomic_path
from granular.io.runfile import read_run
from granular.io.snakemake_job import start
from granular.physics.extraction import extract_run


def main(sm):
    log = start(sm)
    run = read_run(sm.input.run)
    extract = extract_run(run, sm.params.measurement, sm.params.simulation)
    text = json.dumps(extract)
    with atomic_path(sm.output[0]) as tmp, open(tmp, "w") as f:
        f.write(text)
    log.info("%s: %s run, %d control points", sm.input.run, extract["status"], len(extract.get("points", {})))


main(snakemake)
