"""Rule stability_table: the stability matrix's table (src/granular/studies/stability.py) and, in the log, its result."""

import xarray as xr

from granular.io.benchmark import read_benchmark
from granular.io.outputs import write_table
from granular.io.runfile import read_run
from granular.io.snakemake_job import per_run, start
from granular.studies import stability


def main(sm):
    log = start(sm)
    scenes, seeds = sm.params.scenes, sm.params.seeds
    runs, benchmarks = per_run(sm.input.runs, seeds), per_run(sm.input.benchmarks, seeds)
    p_ref = stability.reference_load(scenes)
    rows = []
    for scene, path in zip(scenes, sm.input.ensembles, strict=True):
        with xr.open_dataset(path) as ds:
            scene_runs = {seed: read_run(runs[scene, seed]) for seed in seeds[scene]}
            scene_benchmarks = {seed: read_benchmark(benchmarks[scene, seed]) for seed in seeds[scene]}
            rows.extend(stability.scene_rows(scene, scenes[scene], ds, scene_runs, scene_benchmarks, p_ref))
    write_table(rows, sm.output.table, stability.COLUMNS, nan="")
    for row in rows:
        log.info(
            "%s seed %s: %s %s (expected %s)", row["case"], row["seed"], row["verdict"], row["cause"], row["expected"]
        )
    wrong = stability.not_as_expected(rows)
    if wrong:
        log.error("stability matrix FAILED: %d of %d runs not as expected: %s", len(wrong), len(rows), "; ".join(wrong))
    else:
        log.info("stability matrix passed: all %d runs as expected", len(rows))


main(snakemake)
