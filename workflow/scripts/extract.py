"""Rule extract: one run file → its JSON extract (workflow/DATASET.md), written atomically."""

import json
from pathlib import Path

from granular.extraction import extract_run
from granular.runfile import read_run
from granular.smk import start


def main(sm):
    log = start(sm)
    run = read_run(sm.input.run)
    extract = extract_run(run, sm.params.measurement, sm.params.simulation)
    out = Path(sm.output[0])
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(json.dumps(extract))
    tmp.replace(out)
    log.info("%s: %s run, %d control points", sm.input.run, extract["status"], len(extract.get("points", {})))


main(snakemake)
