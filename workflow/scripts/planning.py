"""Rule planning: every scene's ensemble.nc and simulate benchmarks → tables/planning.csv, the
packings and core-hours for a relative SE of 10 %, 5 %, 2 %, 1 % (granular.studies.ensemble_planning)."""

import xarray as xr

from granular.io.benchmark import read_benchmark
from granular.io.outputs import write_table
from granular.io.snakemake_job import start
from granular.stats import stopping
from granular.studies import ensemble_planning


def main(sm):
    log = start(sm)
    rows = []
    for scene, case in sm.params.scenes.items():
        with xr.open_dataset(sm.input[f"ensemble_{scene}"]) as ds:
            runs = stopping.runs_from_dataset(ds.load())
        cpu = [read_benchmark(path)["cpu_s"] for path in sm.input[f"benchmarks_{scene}"]]
        rows += ensemble_planning.scene_rows(scene, case, sm.params.points[scene], runs, cpu)
    write_table(rows, sm.output.table)
    log.info("%d rows over %d scenes", len(rows), len(sm.params.scenes))


main(snakemake)
