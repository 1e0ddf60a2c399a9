"""Rule response_scene (Case 2): ensemble.nc + analysis.json → the load fraction by depth, the band
profiles beside the continuum and the structure under the footing per packing (tables and figures)."""

import json

import numpy as np
import pandas as pd
import xarray as xr

from granular import figures
from granular.analysis import response
from granular.io.outputs import write_frame
from granular.io.snakemake_job import start


def main(sm):
    log = start(sm)
    with xr.open_dataset(sm.input.ensemble) as ds:
        ds.load()
    with open(sm.input.analysis) as f:
        result = json.load(f)
    scene, out = sm.wildcards.scene, sm.output
    level = sm.params.analysis["level"]
    res = response.scene_tables(ds, level, sm.params.analysis["load_level"])
    if res is None:
        text = f"{scene}: no successful Case 2 run with a response (failed seeds {result['failed_seeds']})"
        for path in (out.load_figure, out.profile_figure, out.structure_figure):
            figures.notice_figure(text, path)
        for path in (out.load_table, out.profile_table, out.structure_table):
            write_frame(pd.DataFrame([{"note": text}]), path)
        log.warning("%s", text)
        return
    arr, stress = res["arrays"], res["point_stress"]
    write_frame(pd.DataFrame(res["load"]), out.load_table)
    write_frame(pd.DataFrame(res["profile"]), out.profile_table)
    write_frame(pd.DataFrame(res["structure"]), out.structure_table)
    figures.load_by_depth_figure(res["load"], arr, scene, out.load_figure)
    figures.response_profile_figure(res["profile"], scene, out.profile_figure)
    expected = {p: result["points"][p]["components"]["zz"]["expected"] for p in stress if p in result["points"]}
    angle = arr["region"]["lattice_angle"][:, response.STATES.index("stop")]
    figures.structure_figure(angle, stress, expected, res["force_pdf"], arr["fbin_f"], scene, out.structure_figure)
    fractions = {r["slab_h"]: round(r["load_fraction"], 3) for r in res["load"] if np.isfinite(r["load_fraction"])}
    log.info("%s: load fraction by slab height %s over %d packings", scene, fractions, len(arr["seed"]))


main(snakemake)
