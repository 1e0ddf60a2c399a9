"""Measurements of one packing: cells, control-region stress, bands, packing-sample rows, and the
footing's response (physics/response.py).

Input: a `runfile.Run`; output: a JSON-ready dict (the per-run extract, see workflow/DATASET.md).
"""

import numpy as np

from granular.io.outputs import nan_to_none
from granular.physics import cells, crystal_order, fabric, gravity_fit, response
from granular.scene import control_points


def _stress_entry(stress, area, control_volume):
    cell_stress = stress / area
    return {"cell_stress": cell_stress.tolist(), "extensive_stress": (cell_stress * control_volume).tolist()}


def _cells(run, box, mean_diameter):
    """Free surface (column tops of width D), domain polygon and clipped Voronoi cell areas."""
    return cells.packing_cells(run.x, run.h, run.r, box, column_width=mean_diameter)


def cell_areas(run, mean_diameter):
    """V^m of every grain of one packing's final state, in run-file order (the extract's cells)."""
    return _cells(run, run.meta["box"], mean_diameter)[2]


def _away(run, box, prof_cfg):
    """The grains the band profile uses: farther than the wall clearance from both side walls."""
    clear = prof_cfg["wall_clearance"]
    return (run.x - box["x_min"] > clear) & (box["x_max"] - run.x > clear)


def floor_disk_area(meta):
    """Σ π r² of a rough floor's fixed disks (meta `floor`, yade/FORMAT.md); 0 on the flat floor."""
    return float(np.sum(np.pi * np.asarray(meta.get("floor", {}).get("r", []), float) ** 2))


def _profile(run, area, zs, box, prof_cfg):
    """Band profile of one packing away from the walls, and which bands the gravity fit may use."""
    floor_h = box["floor_h"]
    away = _away(run, box, prof_cfg)
    surface = float(np.median(zs))
    centres, sxx, szz, band_area = gravity_fit.band_profile(
        run.h, run.stress, area, away, prof_cfg["bin_height"], top=float(zs.max())
    )
    half = 0.5 * prof_cfg["bin_height"]
    fit_band = (
        (centres - half >= floor_h + prof_cfg["floor_clearance"])
        & (centres + half <= surface - prof_cfg["surface_clearance"])
        & (band_area > 0)
    )
    return surface, centres, sxx, szz, fit_band


def _profile_entry(centres, sxx, szz, fit_band):
    return {
        "h": centres.tolist(),
        "sigma_xx": nan_to_none(sxx.tolist()),
        "sigma_zz": nan_to_none(szz.tolist()),
        "used_in_fit": fit_band.tolist(),
    }


def extract_run(run, measurement, simulation):
    """The continuum parameters (H, γ, n, K₀, r²) are fitted on the packing before any surface load
    (`run.unloaded`: Case 2's pre-load state, recorded at the end of the deposition); the control
    regions and the loaded profile (a diagnostic) come from the final state."""
    meta = run.meta
    base = {
        "seed": meta["seed"],
        "status": meta["status"],
        "cause": meta.get("cause", ""),
        "meta": {
            k: meta.get(k)
            for k in (
                "dt",
                "stages",
                "timing",
                "unbalanced_force",
                "kinetic_energy",
                "max_overlap_ratio",
                "total_weight",
                "reactions",
                "footing",
                "n_particles",
                "yade_version",
                "config_hash",
                "machine",
            )
        },
    }
    if not run.ok:
        return base
    box = meta["box"]
    x_min, x_max = box["x_min"], box["x_max"]
    d = simulation["mean_diameter"]
    zs, domain, area = _cells(run, box, d)
    vc = measurement["control_volume"]

    points = {}
    for name, px, ph, sign in control_points(measurement):
        i = int(cells.cell_containing(run.x, run.h, px, ph)[0])
        points[name] = {
            "x": px,
            "h": ph,
            "mirror_sign": sign,
            "grain": int(run.id[i]),
            "cell_area": float(area[i]),
            **_stress_entry(run.stress[i], area[i], vc),
        }

    prof_cfg = measurement["profile"]
    loaded = _profile(run, area, zs, box, prof_cfg)
    unloaded = run.unloaded
    if unloaded is run:
        pre_zs, pre_area, pre = zs, area, loaded
    else:
        pre_zs, _, pre_area = _cells(unloaded, box, d)
        pre = _profile(unloaded, pre_area, pre_zs, box, prof_cfg)
    surface, centres, sxx, szz, fit_band = pre
    fit = gravity_fit.fit_gravity_profile(
        centres[fit_band], szz[fit_band], sxx[fit_band], simulation["density"], simulation["gravity"]
    )
    # the solid below H: the grains and a rough floor's disks (boundary bodies, but solid all the same)
    solid = np.sum(np.pi * run.r**2) + floor_disk_area(meta)
    fit["porosity_disks"] = float(1.0 - solid / ((x_max - x_min) * fit["H"]))
    fit["surface_mean_top"] = float(np.mean(pre_zs))
    fit["hexatic_order"] = crystal_order.hexatic_order(unloaded.x, unloaded.h, run.r, x_min, x_max, box["floor_h"])[0]
    fit["psi6_shared"], fit["lattice_angle"] = crystal_order.shared_order(
        unloaded.x, unloaded.h, run.r, x_min, x_max, box["floor_h"]
    )
    bands = (_away(unloaded, box, prof_cfg), prof_cfg["bin_height"], fit_band)
    fit.update(fabric.decomposition(unloaded, pre_area, bands))
    fit = nan_to_none(fit)  # no contacts (a version-2 file), no interior: null in the JSON, NaN in the dataset
    reactions = meta["reactions"]
    footing = meta.get("footing")
    # forces by the grains on the boundaries balance the weight: Σ F_z = −W
    vertical = sum(reactions[k][1] for k in ("floor", "left_wall", "right_wall"))
    vertical += footing["force"][1] if footing else 0.0
    out = dict(
        base,
        domain_area=float(domain.area),
        cell_area_sum=float(area.sum()),
        surface_h=surface,
        points=points,
        fit=fit,
        force_balance_error=abs(vertical + meta["total_weight"]) / meta["total_weight"],
        profile=_profile_entry(centres, sxx, szz, fit_band),
    )
    if unloaded is not run:
        out["loaded_profile"] = _profile_entry(*loaded[1:])
    h_o = response.control_height(measurement["points"])
    out["response"] = nan_to_none(response.run_response(run, d, h_o, measurement.get("response")))
    band = measurement.get("packing_sample")
    if band:
        ph = measurement["points"][band["point"]][1]
        sel = (
            (np.abs(run.h - ph) <= band["band_half_height"])
            & (run.x - x_min > band["wall_clearance"])
            & (x_max - run.x > band["wall_clearance"])
        )
        sigma = run.stress[sel] / area[sel, None, None]
        out["sample"] = {"x": run.x[sel].tolist(), "h": run.h[sel].tolist(), "extensive_stress": (sigma * vc).tolist()}
    return out
