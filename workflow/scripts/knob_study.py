"""Rule knob_study: error against cost of the numerical knobs (src/granular/studies/knobs.py): table and figure."""

import xarray as xr

from granular import figures
from granular.io.benchmark import read_benchmark
from granular.io.outputs import write_table
from granular.io.snakemake_job import per_run, start
from granular.studies import knobs


def main(sm):
    log = start(sm)
    seeds = sm.params.seeds
    benchmarks = per_run(sm.input.benchmarks, seeds)
    settings = {scene: knobs.knob_values(sim) for scene, sim in sm.params.scenes.items()}
    stats = {}
    for scene, path in zip(sm.params.scenes, sm.input.ensembles, strict=True):
        failed_cpu = {seed: read_benchmark(benchmarks[scene, seed])["cpu_s"] for seed in seeds[scene]}
        with xr.open_dataset(path) as ds:
            stats[scene] = knobs.scene_stats(ds, failed_cpu)
    rows = knobs.knob_rows(settings, stats, sm.params.default_scene)
    for row in rows:
        log.info("%s", row)
    write_table(rows, sm.output.table)
    figures.knob_figure(rows, knobs.QUANTITIES, sm.output.figure)


main(snakemake)
