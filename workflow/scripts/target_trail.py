"""Rule target_trail: a scene's batch decisions, ensemble.nc and simulate benchmarks → its decision
trail (target/trail.json), the trail's table and the figure of the relative SE against M and CPU-hours."""

import json

import pandas as pd
import xarray as xr

from granular.figures import target
from granular.io.benchmark import read_benchmark
from granular.io.outputs import write_frame, write_json
from granular.io.snakemake_job import start
from granular.stats import stopping
from granular.studies import adaptive_trail


def main(sm):
    log = start(sm)
    decisions = []
    for path in sm.input.decisions:
        with open(path) as f:
            decisions.append(json.load(f))
    with xr.open_dataset(sm.input.ensemble) as ds:
        runs = stopping.runs_from_dataset(ds.load())
    cpu = [read_benchmark(path)["cpu_s"] for path in sm.input.benchmarks]
    result = {"scene": sm.wildcards.scene, **adaptive_trail.scene_trail(decisions, runs, cpu)}
    write_json(result, sm.output.trail)
    write_frame(pd.DataFrame(adaptive_trail.trail_rows(result)), sm.output.table)
    target.target_figure(result, sm.wildcards.scene, sm.output.figure)
    log.info("%s: %s", sm.wildcards.scene, result["stopped"])


main(snakemake)
