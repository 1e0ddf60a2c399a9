"""Rule protocol_study: the Case 2 protocol study's table, speed steps and figure (src/granular/studies/protocols.py)."""

import json

import xarray as xr

from granular.figures.protocols import protocol_figure
from granular.io.outputs import write_table
from granular.io.snakemake_job import start
from granular.studies import protocols


def main(sm):
    log = start(sm)
    rows, values, points = [], {}, []
    for scene, ens, res in zip(sm.params.scenes, sm.input.ensembles, sm.input.analyses, strict=True):
        with open(res) as f:
            result = json.load(f)
        with xr.open_dataset(ens) as ds:
            ds.load()
        rows.append(protocols.scene_row(scene, ds, result))
        values[scene] = protocols.point_values(ds)
        points = points or list(values[scene])
    steps = protocols.speed_steps(values, rows)
    for low, high in protocols.plateaus(steps):
        log.info("plateau (every step within 1 SE): %.3g to %.3g m/s", low, high)
    write_table(rows, sm.output.table)
    write_table(steps or [{"from": "", "to": ""}], sm.output.steps)
    protocol_figure(rows, points, sm.params.mean_diameter, sm.output.figure)
    log.info("%d scenes, %d speed steps", len(rows), len(steps))


main(snakemake)
