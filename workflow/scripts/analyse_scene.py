"""Rule analyse_scene: results/<study>/<scene>/ensemble.nc → analysis.json + convergence table."""

import pandas as pd
import xarray as xr

from granular import analysis
from granular.io.outputs import write_frame, write_json
from granular.io.snakemake_job import start


def main(sm):
    log = start(sm)
    with xr.open_dataset(sm.input.ensemble) as ds:
        ds.load()
    result = analysis.scene_analysis(ds, sm.params.analysis)
    log.info(
        "%s: %d of %d runs ok, %d points, load level of the tests: %s",
        sm.wildcards.scene,
        result["n_ok"],
        result["n_runs"],
        len(result["points"]),
        result["load_level"] or "no load",
    )
    write_json(result, sm.output.analysis)
    write_frame(pd.DataFrame(analysis.convergence_rows(ds, result)), sm.output.convergence)


main(snakemake)
