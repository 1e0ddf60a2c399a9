"""Rule independence: the scenes' correlation.json, ensemble.nc and analysis.json → the study's
independence tables (correlation lengths and N_eff, hypothesis iii, the measured frame, the packing
sample against the ensemble) and independence.json for the figures (src/granular/studies/independence_tests.py)."""

import json

import pandas as pd
import xarray as xr

from granular.io.outputs import write_frame, write_json
from granular.io.snakemake_job import start
from granular.studies import independence_tests


def load(path):
    with open(path) as f:
        return independence_tests.none_to_nan(json.load(f))


def main(sm):
    log = start(sm)
    cfg = sm.params.analysis

    corr = {res["scene"]: res for res in map(load, sm.input.correlations)}
    results = {res["scene"]: res for res in map(load, sm.input.analyses)}
    measurements = {}
    normal_shear = []
    for scene, path in zip(sm.params.scenes, sm.input.ensembles, strict=True):
        with xr.open_dataset(path) as ds:
            ds.load()
        measurements[scene] = json.loads(ds.attrs.get("measurement_config", "{}"))
        normal_shear += independence_tests.normal_shear_rows(
            scene,
            ds,
            results[scene],
            cfg["level"],
            cfg["correlation"]["bootstrap"],
            int(cfg["seed"]),
            cfg["correlation"],
        )
    tables = {
        "correlation": independence_tests.correlation_rows(corr),
        "normal_shear": normal_shear,
        "frame": independence_tests.frame_rows(corr),
        "packing_sample": independence_tests.packing_sample_rows(results, corr, measurements),
    }
    EMPTY = {
        "correlation": "no scene writes grains.nc (gather.grains: false)",
        "frame": "no scene writes grains.nc",
        "normal_shear": "no analysed point",
        "packing_sample": "no scene with a packing sample (and grains.nc)",
    }
    for name, rows in tables.items():
        write_frame(pd.DataFrame(rows or [{"note": EMPTY[name]}]), getattr(sm.output, name))
        log.info("%s: %d rows", name, len(rows))
    write_json({"scenes": corr, **tables}, sm.output.json)


main(snakemake)
