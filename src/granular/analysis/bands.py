"""A scene's pooled band samples and their tests (hypothesis (iv) with every grain of every band):
the sample streamed from grains.nc (stats/band_samples.py), the tests per band, region and component
(stats/band_tests.py) and the table's rows (the packings a target interval needs:
studies/ensemble_planning.band_rows)."""

import numpy as np
import xarray as xr

from granular.analysis.scene import ok_runs, packing_parameters
from granular.io import grain_dataset
from granular.scene import Scene
from granular.stats import band_samples, band_tests, correlation, grain_bands

COMPONENTS = ("11", "33")  # the normal components; the shear is "13"
ALL = "all"  # Case 2: the three regions together (|x| ≤ region_edges[1])
# a Case 2 region whose median load share of the continuum's pressure is below this tests the
# gravity field more than the footing's: the table says so (load_small)
LOAD_SMALL = 0.25


def seed_parameters(ds):
    """(per seed {parameter: value} of the ok packings, footing half-width a, loaded, D) from the
    scene's ensemble.nc."""
    params, a = packing_parameters(ds)
    seeds = [int(s) for s in ds["run"].values[ok_runs(ds)]]
    per_seed = {s: {k: float(v[i]) for k, v in params.items()} for i, s in enumerate(seeds)}
    return per_seed, float(a), Scene.of_dataset(ds).loaded, float(ds.attrs["mean_diameter"])


def scene_sample(grains_path, per_seed, a, loaded, measurement, cfg, load_level, mean_diameter):
    """(pooled sample, info) of every packing's band grains (band_samples.packing_sample) with its
    continuum parameters per_seed (seed_parameters; a packing without them, or with a NaN fit, is
    skipped and named), read from grains.nc a few runs at a time (grain_dataset.iter_runs): memory
    holds the band grains and one block of runs."""
    level = load_level if loaded else "surface"
    bands = grain_bands.scene_bands(measurement, mean_diameter, cfg)
    with xr.open_dataset(grains_path) as g:
        box = {k: float(g.attrs.get(f"box_{k}", np.nan)) for k in ("x_min", "x_max", "floor_h")}
    edges = [float(e) for e in cfg["region_edges"]]
    samples, skipped = [], []
    for seed, grains in grain_dataset.iter_runs(grains_path, ("x", "h", "cell_area", "stress")):
        p = per_seed.get(seed)
        if p is None or not np.all(np.isfinite([p["H"], p["gamma"], p["K0"]])):
            skipped.append(seed)
            continue
        samples += [band_samples.packing_sample(seed, grains, p, a, level, b, box, edges) for b in bands]
    info = {
        "bands": bands,
        "footing_half_width": float(a),
        "region_edges": edges,
        "load_level": level if loaded else "none (Case 1)",
        "skipped_seeds": skipped,
    }
    return band_samples.pooled(samples), info


def region_masks(sample, loaded):
    """{region: mask} of the tested regions: `band` (Case 1); under, beside, far and all (Case 2)."""
    region = np.asarray(sample["region"]).astype(str)
    if not loaded:
        return {band_samples.BAND: region == band_samples.BAND}
    masks = {r: region == r for r in band_samples.REGIONS_CASE2}
    return masks | {ALL: np.isin(region, band_samples.REGIONS_CASE2)}


def scene_tests(sample, loaded, cfg, corr_cfg, level, seed):
    """[{band_h, region, n, packings, units, load_share, components: {11, 33, 13}}] of every band
    height and region with grains (band_tests per component; the CCDFs for the figure)."""
    n_boot = int(cfg["bootstrap"])
    out = []
    for i, h in enumerate(np.unique(sample["band_h"])):
        in_band = sample["band_h"] == h
        for j, (region, mask) in enumerate(region_masks(sample, loaded).items()):
            sel = in_band & mask
            if not sel.any():
                continue
            x, seeds = sample["x"][sel], sample["seed"][sel]
            units, n_units = correlation.sample_units(x, seeds, corr_cfg["block_grains"], corr_cfg["min_units"])
            s = seed + 1009 * i + 101 * j
            comps = {}
            for c in COMPONENTS:
                v = sample[f"ratio_{c}"][sel]
                comps[c] = band_tests.normal_tests(v, units, level, n_boot, s, cfg["below"])
                comps[c]["ccdf"] = ccdf_entry(v, units, level, n_boot, s)
            shear = sample["shear_13"][sel]
            comps["13"] = band_tests.shear_tests(shear, units, level, n_boot, s)
            b = comps["13"]["b"]
            comps["13"]["ccdf_positive"] = ccdf_entry(shear / b, units, level, n_boot, s)
            comps["13"]["ccdf_negative"] = ccdf_entry(-shear / b, units, level, n_boot, s)
            packings = len(np.unique(seeds))
            out.append(
                {
                    "band_h": float(h),
                    "region": region,
                    "n": int(sel.sum()),
                    "packings": packings,
                    "units": int(n_units),
                    "resampled": "packings" if n_units == packings else f"blocks of {corr_cfg['block_grains']} grains",
                    "grains_per_packing": float(sel.sum() / packings),
                    "load_share": float(np.median(sample["load_share"][sel])),
                    "components": comps,
                }
            )
    return out


def ccdf_entry(v, units, level, n_boot, seed):
    ccdf, lo, hi = band_tests.ccdf_band(v, units, level, n_boot, seed)
    return {"t": band_tests.CCDF_GRID.tolist(), "ccdf": ccdf.tolist(), "low": lo.tolist(), "high": hi.tolist()}


def table_rows(scene, results):
    """One row per band, region and component: the estimates, intervals and verdicts."""
    rows = []
    for r in results:
        for c, e in r["components"].items():
            row = {
                "scene": scene,
                "band_h": r["band_h"],
                "region": r["region"],
                "component": c,
                "n": e["n"],
                "packings": r["packings"],
                "units": r["units"],
                "load_share": r["load_share"],
                "load_small": bool(r["region"] != band_samples.BAND and r["load_share"] < LOAD_SMALL),
                "mean": e["mean"],
                "mean_lo": e["mean_ci"][0],
                "mean_hi": e["mean_ci"][1],
            }
            if c == "13":
                row |= {
                    "mad_sd": e["mad_sd"],
                    "mad_sd_lo": e["mad_sd_ci"][0],
                    "mad_sd_hi": e["mad_sd_ci"][1],
                    "normal_excluded": e["normal_excluded"],
                }
            else:
                row |= {
                    "k": e["shape"],
                    "k_lo": e["shape_ci"][0],
                    "k_hi": e["shape_ci"][1],
                    "p_below": e["p_below"],
                    "p_below_lo": e["p_below_ci"][0],
                    "p_below_hi": e["p_below_ci"][1],
                    "ks_fitted_pvalue": e["ks_fitted_pvalue"],
                }
            row |= {"ks_pvalue": e["ks_pvalue"], "holds": e["holds"], "fails_in": " ".join(e["fails_in"])}
            rows.append(row)
    return rows
