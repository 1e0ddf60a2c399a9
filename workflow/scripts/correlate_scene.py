"""Rule correlate_scene: <scene>/grains.nc + ensemble.nc → correlation.json (the spatial correlation
along the band at each control height and the measured frame; src/granular/stats/correlation.py) and the
correlation function as a table."""

import numpy as np
import pandas as pd
import xarray as xr

from granular.analysis import packing_parameters
from granular.io import grain_dataset
from granular.io.outputs import write_frame, write_json
from granular.io.snakemake_job import start
from granular.scene import Scene
from granular.stats import correlation, grain_bands
from granular.studies import measured_frame


def main(sm):
    log = start(sm)
    cfg, app_cfg = sm.params.analysis["correlation"], sm.params.application
    level, seed = sm.params.analysis["level"], int(sm.params.analysis["seed"])
    measurement = sm.params.measurement
    with xr.open_dataset(sm.input.ensemble) as ds:
        ds.load()
    params, a = packing_parameters(ds)
    ok_seeds = [int(s) for s in ds["run"].values[ds["status"].values == "ok"]]
    per_seed = {s: {k: float(v[i]) for k, v in params.items()} for i, s in enumerate(ok_seeds)}
    scene = Scene.of_dataset(ds)
    D, load_level = scene.mean_diameter, scene.load_level(sm.params.analysis["load_level"])
    bands = grain_bands.scene_bands(measurement, D, cfg)
    with xr.open_dataset(sm.input.grains) as g:
        box = {k: float(g.attrs.get(f"box_{k}", float("nan"))) for k in ("x_min", "x_max", "floor_h")}
    packings = {b["h"]: [] for b in bands}
    skipped = []
    for run_seed, v in grain_dataset.iter_runs(sm.input.grains):
        p = per_seed.get(run_seed)
        if p is None or not np.all(np.isfinite([p["H"], p["gamma"], p["K0"]])):  # no continuum: NaN fit
            skipped.append(run_seed)
            continue
        for b in bands:
            packings[b["h"]].append(
                dict(
                    grain_bands.packing_band(
                        v["x"],
                        v["h"],
                        v["stress"],
                        v["cell_area"],
                        p,
                        a,
                        load_level,
                        b["h"],
                        b["half_height"],
                        box,
                        b["wall_clearance"],
                    ),
                    seed=run_seed,
                )
            )
    out = {
        "scene": scene.name,
        "case": scene.case,
        "mean_diameter": D,
        "load_level": load_level if scene.loaded else None,
        "skipped_seeds": skipped,
        "bands": [],
    }
    rows = []
    for i, b in enumerate(bands):
        band = packings[b["h"]]
        corr = correlation.band_correlation(
            band, D, cfg, app_cfg["n_values"], app_cfg["quantile"], level, seed + 101 * i
        )
        frame = measured_frame.frame_table(band, corr, cfg, app_cfg, level, seed + 101 * i)
        log.info(
            "band h = %g m: %d packings, %d grains (%s); zz: l = %.3g D, l_I = %.3g D",
            b["h"],
            corr["n_packings"],
            corr["n_grains"],
            corr["resampling"],
            corr["components"]["zz"]["length_D"],
            corr["components"]["zz"]["integral_scale_D"],
        )
        out["bands"].append({**b, "correlation": corr, "frame": frame})
        for c, e in corr["components"].items():
            for j, r in enumerate(corr["r_D"]):
                rows.append(
                    {
                        "h": b["h"],
                        "points": " ".join(b["points"]),
                        "component": c,
                        "r_D": r,
                        "r_mean_D": corr["r_mean_D"][j],
                        "pairs": corr["pairs_r"][j],
                        "rho": e["rho_r"][j],
                        "rho_lo": e["rho_r_ci"][0][j],
                        "rho_hi": e["rho_r_ci"][1][j],
                        "rho_se": e["rho_r_se"][j],
                    }
                )
    write_json(out, sm.output.json)
    write_frame(pd.DataFrame(rows), sm.output.correlogram)


main(snakemake)
