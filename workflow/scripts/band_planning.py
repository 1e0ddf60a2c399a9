"""Rule band_planning: every grain scene's band_tests.json and simulate benchmarks →
tables/band_planning.csv, the packings and core-hours a target interval on the band samples' mean
ratio and Gamma shape k needs (granular.studies.ensemble_planning.band_rows)."""

import json

import numpy as np

from granular.io.benchmark import read_benchmark
from granular.io.outputs import write_table
from granular.io.snakemake_job import start
from granular.studies import ensemble_planning


def main(sm):
    log = start(sm)
    rows = []
    for scene, case in sm.params.scenes.items():
        with open(sm.input[f"bands_{scene}"]) as f:
            result = json.load(f)
        cpu = np.nansum([read_benchmark(path)["cpu_s"] for path in sm.input[f"benchmarks_{scene}"]])
        packings = max((r["packings"] for r in result["results"]), default=0)
        per_packing = cpu / packings if packings else float("nan")
        rows += ensemble_planning.band_rows(scene, case, result, per_packing, sm.params.targets, result["level"])
    write_table(rows, sm.output.table)
    log.info("%d rows over %d scenes", len(rows), len(sm.params.scenes))


main(snakemake)
