"""Rule application: buried-frame CV95 table from the idealised and the measured distribution.

The measured sample is the application point's Σ in the component the config names, in the same
fixed principal frame the scene's analysis uses for that point (analysis.json `frame_theta`)."""

import json

import pandas as pd
import xarray as xr

from granular import analysis
from granular.io.outputs import write_frame, write_json
from granular.io.snakemake_job import start
from granular.physics import continuum
from granular.studies import application


def main(sm):
    log = start(sm)
    cfg = sm.params.analysis["application"]
    with open(sm.input.analysis) as f:
        theta = json.load(f)["points"][cfg["point"]]["frame_theta"]
    with xr.open_dataset(sm.input.ensemble) as ds:
        ds.load()
    _, _, T = analysis.collect_samples(ds)[cfg["point"]]
    measured = continuum.components(T, float("nan") if theta is None else theta)[cfg["component"]]
    rows = application.application_table(
        cfg["n_values"],
        cfg["trials"],
        sm.params.analysis["seed"],
        measured,
        cfg["quantile"],
        sm.params.analysis["level"],
    )
    log.info(
        "application from %s:%s %s (frame θ = %s rad), %d measured values",
        cfg["scene"],
        cfg["point"],
        cfg["component"],
        theta,
        len(measured),
    )
    write_json(
        {
            "source": {k: cfg[k] for k in ("scene", "point", "component")},
            "n_measured": int(len(measured)),
            "frame_theta": theta,
            "trials": cfg["trials"],
            "quantile": cfg["quantile"],
            "rows": rows,
        },
        sm.output.json,
    )
    write_frame(pd.DataFrame(rows), sm.output.table)


main(snakemake)
