"""The footing's response over a Case 2 ensemble (physics/response.py and structure.py measure one
packing; docs/science.md, "The response to the footing"): the load fraction by depth, the band
profiles beside the strip-load continuum, and the structure under the footing per packing.

Every interval is over packings: a packing's value (its slab force, its bin mean) is one sample, the
standard error is sd/√M over the M packings and the interval Student's t with M − 1 degrees of
freedom (sample_stats.sample_mean). The grains of one packing share its force chains, so an error
over grains would be too small.

The continuum is evaluated per packing as the expected values at the points are (analysis/scene.py,
continuum.packing_tensors): the packing's own H, γ, K₀, its footing's actual load p = F/2a, centre
x₀ and base, the strip load at the free surface H (or at the base, analysis key `load_level`). A
bin's continuum value is the field's mean over the bin's area on both folded sides (GRID × GRID
points per side, σ_xz sign-flipped on x < 0, as the data), so it is the same average as the data's.

Entry points: `scene_tables(ds)` for an ensemble.nc (the workflow's rule response_scene), and
`runs_tables(paths, measurement, simulation)` for any list of run files (the bench's: the
workflow's extraction per file, its gravity fit giving H, γ, K₀). Both return the same tables; the
arrays between are {"seed", "slab_h", "thickness", "load_fraction", "force", "total_force",
"footing_force", "band_h", "half_height", "xbin_x", "bin_width", "band_stress",
"band_delta_stress", "band_count", "region" {name: (M, 2) over STATES}, "force_pdf" (M, 2, bins),
"fbin_f"} (`arrays(ds)`, or `stack` of physics.response.run_response dicts)."""

import numpy as np

from granular.analysis.scene import ok_runs, packing_parameters, tensors
from granular.io.outputs import with_interval
from granular.io.runfile import read_run
from granular.physics import continuum, structure
from granular.physics.extraction import extract_run
from granular.scene import mirror_name, reflected
from granular.stats import sample_stats

STATES = ("stop", "preload")
REGION_KEYS = (
    "n_grains",
    "psi6",
    "psi6_shared",
    "lattice_angle",
    "coordination",
    "rattler_fraction",
    "mean_normal_force",
    "n_force_contacts",
)
POINTS = ("O", "A", mirror_name("A"))  # the points whose Σ_zz the structure table sets beside the lattice angle
PROFILE_COMPONENTS = {"zz": 3, "xx": 0, "xz": 1}  # index in the flattened (xx, xz, zx, zz) tensor
GRID = 4  # points per bin side and direction for the bin's continuum mean


def arrays(ds):
    """The response arrays of an ensemble.nc's ok runs (module docstring); None if it has none."""
    if "slab_load_fraction" not in ds:
        return None
    ok = ok_runs(ds)

    def v(name):
        return np.asarray(ds[name].values[ok], float)

    return {
        "seed": np.asarray(ds["seed"].values[ok]),
        "slab_h": ds["slab_h"].values,
        "thickness": float(ds["slab_thickness"]),
        "load_fraction": v("slab_load_fraction"),
        "force": v("slab_force"),
        "total_force": v("slab_total_force"),
        "footing_force": v("footing_force"),
        "band_h": ds["band_h"].values,
        "half_height": float(ds["band_half_height"]),
        "xbin_x": ds["xbin_x"].values,
        "bin_width": float(ds["xbin_width"]),
        "band_stress": v("band_stress"),
        "band_delta_stress": v("band_delta_stress"),
        "band_count": v("band_count"),
        "region": {k: v(f"region_{k}") for k in REGION_KEYS},
        "force_pdf": v("region_force_pdf"),
        "fbin_f": ds["fbin_f"].values,
    }


def stack(results):
    """The same arrays from a list of physics.response.run_response dicts (one per packing)."""
    first = results[0]

    def get(part, key):
        return np.array([r[part][key] for r in results], dtype=float)

    def region(state, key):
        return [np.nan if r["structure"].get(state) is None else r["structure"][state][key] for r in results]

    edges = structure.FORCE_EDGES
    n_bins = len(edges) - 1
    return {
        "seed": np.arange(len(results)),
        "slab_h": np.asarray(first["slab"]["h"]),
        "thickness": first["slab"]["thickness"],
        "load_fraction": get("slab", "load_fraction"),
        "force": get("slab", "force"),
        "total_force": get("slab", "total_force"),
        "footing_force": np.array([r["footing"]["force"][1] if r["footing"] else np.nan for r in results]),
        "band_h": np.asarray(first["band"]["h"]),
        "half_height": first["band"]["half_height"],
        "xbin_x": np.asarray(first["band"]["x"]),
        "bin_width": first["band"]["bin_width"],
        "band_stress": get("band", "stress"),
        "band_delta_stress": get("band", "delta_stress"),
        "band_count": get("band", "count"),
        "region": {k: np.array([region(s, k) for s in STATES], dtype=float).T for k in REGION_KEYS},
        "force_pdf": np.array(
            [[(r["structure"].get(s) or {}).get("force_pdf", [np.nan] * n_bins) for s in STATES] for r in results],
            dtype=float,
        ),
        "fbin_f": 0.5 * (edges[:-1] + edges[1:]),
    }


def continuum_fraction(params, a, slab_h, box_width, load_level="surface", n=2001):
    """(packings, slabs): the strip load's vertical force across the box width at each slab's depth
    over 2a·p (the half-space's whole load is 1 at any depth; the box's width cuts off its tails)."""
    xs = np.linspace(-box_width / 2, box_width / 2, n)
    level = np.asarray(params["H"] if load_level == "surface" else params["h_base"], float)
    x0 = np.asarray(params["x0"], float)
    out = np.full((len(level), len(slab_h)), np.nan)
    for j, hs in enumerate(slab_h):
        depth = level[:, None] - hs
        szz = continuum.strip_load_stress(xs[None, :], np.where(depth > 0, depth, np.nan), 1.0, a, x0[:, None])[1]
        out[:, j] = np.trapezoid(szz, xs, axis=1) / (2 * a)
    return out


def continuum_bins(params, a, band_h, half_height, xbin_x, bin_width, load_level="surface"):
    """Per packing the continuum's bin means (packings, bands, bins, 4) (Pa, flattened xx, xz, zx,
    zz): (strip load alone, gravity + strip load), as the data's ΔΣ and Σ (module docstring)."""
    n = len(np.asarray(params["H"]))
    unloaded = {k: v for k, v in params.items() if k != "p"}
    offsets = (np.arange(GRID) + 0.5) / GRID - 0.5
    delta = np.zeros((n, len(band_h), len(xbin_x), 2, 2))
    total = np.zeros_like(delta)
    for b, hb in enumerate(band_h):
        for k, xc in enumerate(xbin_x):
            for dh in offsets * 2 * half_height:
                for dx in offsets * bin_width:
                    for side in (1.0, -1.0):
                        T = continuum.packing_tensors(side * (xc + dx), hb + dh, params, a, load_level)
                        G = continuum.packing_tensors(side * (xc + dx), hb + dh, unloaded, a, load_level)
                        if side < 0:
                            T, G = reflected(T), reflected(G)
                        total[:, b, k] += T
                        delta[:, b, k] += T - G
    count = 2 * GRID * GRID
    return (delta / count).reshape(n, len(band_h), len(xbin_x), 4), (total / count).reshape(
        n, len(band_h), len(xbin_x), 4
    )


def load_rows(arr, level=0.95, fraction=None):
    """Per slab: the ensemble's load fraction and forces (mean, SE, t-interval over packings) and
    the continuum's fraction across the box (`fraction` from continuum_fraction, or None)."""
    rows = []
    footing = sample_stats.sample_mean(arr["footing_force"], level)["mean"]
    for j, hs in enumerate(arr["slab_h"]):
        f = sample_stats.sample_mean(arr["load_fraction"][:, j], level)
        force = sample_stats.sample_mean(arr["force"][:, j], level)
        total = sample_stats.sample_mean(arr["total_force"][:, j], level)
        rows.append(
            {
                "slab_h": float(hs),
                "thickness": float(arr["thickness"]),
                "M": f["n"],
                **with_interval("load_fraction", f["mean"], f["ci"]),
                "load_fraction_se": f["se"],
                "force_N_per_m": force["mean"],
                "force_se": force["se"],
                "total_force_N_per_m": total["mean"],
                "total_force_se": total["se"],
                "footing_force_N_per_m": footing,
                "continuum_fraction": float(np.nanmean(fraction[:, j])) if fraction is not None else np.nan,
            }
        )
    return rows


def ratio_to_continuum(m, continuum):
    """The bin's mean over the continuum, with its t interval divided by the same continuum (the
    continuum, averaged over the packings' own parameters, taken as known); NaN where the continuum
    is zero or not given."""
    if not (np.isfinite(continuum) and continuum != 0):
        return {"ratio": np.nan, "ratio_lo": np.nan, "ratio_hi": np.nan}
    lo, hi = sorted(c / continuum for c in m["ci"])
    return {"ratio": m["mean"] / continuum, "ratio_lo": lo, "ratio_hi": hi}


def profile_rows(arr, continuum_delta=None, continuum_total=None, level=0.95):
    """Per band, |x| bin, component (zz, xx, xz) and quantity (delta: stop minus pre-load; total: the
    stop state): mean over packings of the bin means, SE, t-interval, the number of packings and
    the mean grains per bin, the continuum's mean over the same packings (Pa) and the ratio of the
    two with its interval."""
    rows = []
    counts = arr.get("band_count")
    for b, hb in enumerate(arr["band_h"]):
        for k, xc in enumerate(arr["xbin_x"]):
            for comp, c in PROFILE_COMPONENTS.items():
                for quantity, data, model in (
                    ("delta", arr["band_delta_stress"], continuum_delta),
                    ("total", arr["band_stress"], continuum_total),
                ):
                    m = sample_stats.sample_mean(data[:, b, k, c], level)
                    cont = float(np.nanmean(model[:, b, k, c])) if model is not None else np.nan
                    rows.append(
                        {
                            "band_h": float(hb),
                            "x": float(xc),
                            "component": comp,
                            "quantity": quantity,
                            "M": m["n"],
                            **with_interval("mean", m["mean"], m["ci"], "_Pa"),
                            "se_Pa": m["se"],
                            "continuum_Pa": cont,
                            **ratio_to_continuum(m, cont),
                            "grains_per_bin": float(np.nanmean(counts[:, b, k])) if counts is not None else np.nan,
                        }
                    )
    return rows


def structure_rows(arr, point_stress=None):
    """One row per packing: the structure under the footing in both states, the load fraction at
    each slab, and (point_stress: {point name: (M,) Σ_zz at the stop, J/m}) the points' Σ_zz."""
    rows = []
    for i, seed in enumerate(arr["seed"]):
        row = {"seed": int(seed)}
        for name, values in (point_stress or {}).items():
            row[f"Sigma_zz_{name}"] = float(values[i])
        for j, hs in enumerate(arr["slab_h"]):
            row[f"load_fraction_h{hs:g}"] = float(arr["load_fraction"][i, j])
        for s, state in enumerate(STATES):
            for key in REGION_KEYS:
                row[f"{key}_{state}"] = float(arr["region"][key][i, s])
        rows.append(row)
    return rows


def force_pdf_mean(arr, level=0.95):
    """Per state: the ensemble-mean density of f/⟨f⟩ per bin with its t-interval over packings."""
    out = {}
    for s, state in enumerate(STATES):
        stats = [sample_stats.sample_mean(arr["force_pdf"][:, s, k], level) for k in range(arr["force_pdf"].shape[2])]
        out[state] = {
            "mean": np.array([m["mean"] for m in stats]),
            "lo": np.array([m["ci"][0] for m in stats]),
            "hi": np.array([m["ci"][1] for m in stats]),
            "M": max((m["n"] for m in stats), default=0),
        }
    return out


def tables(arr, params, a, box_width, level=0.95, load_level="surface", point_stress=None):
    """Every table of the response from the arrays and the per-packing continuum parameters (params
    over continuum.PARAMETERS, in the arrays' packing order; a the footing's half-width):
    {"load", "profile", "structure", "force_pdf"}."""
    fraction = continuum_fraction(params, a, arr["slab_h"], box_width, load_level)
    bins = (arr["band_h"], arr["half_height"], arr["xbin_x"], arr["bin_width"])
    delta, total = continuum_bins(params, a, *bins, load_level)
    return {
        "load": load_rows(arr, level, fraction),
        "profile": profile_rows(arr, delta, total, level),
        "structure": structure_rows(arr, point_stress),
        "force_pdf": force_pdf_mean(arr, level),
    }


def scene_tables(ds, level=0.95, load_level="surface"):
    """tables() of an ensemble.nc (its ok runs), with Σ_zz at POINTS; None if it has no response or
    no ok run."""
    arr = arrays(ds)
    if arr is None or len(arr["seed"]) == 0:
        return None
    params, a = packing_parameters(ds)
    names = [str(p) for p in ds["point"].values]
    zz = tensors(ds["extensive_stress"].values, [str(c) for c in ds["component"].values])[..., 1, 1]
    stress = {p: zz[ok_runs(ds), names.index(p)] for p in POINTS if p in names}
    out = tables(arr, params, a, float(ds.attrs["box_width"]), level, load_level, stress)
    return dict(out, arrays=arr, point_stress=stress)


def runs_tables(paths, measurement, simulation, level=0.95, load_level="surface"):
    """tables() of run files of one Case 2 scene (yade/FORMAT.md, e.g. bench/footing_protocols.py's),
    through the workflow's extraction (extract_run(run, measurement, simulation): measurement the
    scene's block with the profile keys given, simulation at least mean_diameter, density, gravity
    and box_width). The ok runs only."""
    extracts = [e for e in (extract_run(read_run(p), measurement, simulation) for p in paths) if e["status"] == "ok"]
    footings = [e["meta"]["footing"] for e in extracts]
    a = 0.5 * float(footings[0]["width"])
    params = {k: np.array([e["fit"][k] for e in extracts], float) for k in ("H", "gamma", "K0")}
    params["p"] = np.array([f["force"][1] for f in footings], float) / (2 * a)
    params["x0"] = np.array([f["x_center"] for f in footings], float)
    params["h_base"] = np.array([f["bottom_h"] for f in footings], float)
    arr = stack([e["response"] for e in extracts])
    arr["seed"] = np.array([e["seed"] for e in extracts])
    stress = {
        p: np.array([e["points"][p]["extensive_stress"][1][1] for e in extracts], float)
        for p in POINTS
        if extracts and p in extracts[0]["points"]
    }
    out = tables(arr, params, a, float(simulation["box_width"]), level, load_level, stress)
    return dict(out, arrays=arr, point_stress=stress)
