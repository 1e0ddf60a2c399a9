"""Synthetic ensemble.nc files laid out as workflow/DATASET.md, for testing the analysis.

The per-run extracts are made up and written with the workflow's own writer
(granular.io.ensemble_dataset.EnsembleWriter), so the file has exactly the layout the gather rule produces.

The continuum the samples follow is NOT granular.physics.continuum: it is built here independently, in the
data's frame (x, h) with h UP, compression positive:
  * gravity: σ_xx = K₀γ(H − h), σ_hh = γ(H − h), σ_xh = 0;
  * the strip load: Flamant's line load integrated over the strip with scipy.integrate.quad — a line
    load P = p dξ at the surface point (ξ, h_s) gives the radial stress 2P z'/(π r²) n ⊗ n along
    n = (x − ξ, h − h_s)/r, z' = h_s − h (so σ_xh < 0 right of the footing).
Every packing has its own parameters (H and γ anti-correlated: γH is set by the packing's weight;
K₀, footing load, centre drawn per packing; the load sits at that packing's free surface H, the
footing's base `SETTLEMENT` below it). At every control point the packing's tensor is diagonalised
with numpy.linalg.eigh, and the sample is drawn in that principal frame as Σ₁₁ ~ Exp(σ₁V^c),
Σ₃₃ ~ Exp(σ₃V^c), Σ₁₃ ~ Laplace(0, b) with b = b_over_P · P, P = ½(σ₁ + σ₃)V^c, then rotated back to
x–h: the hypothesis holds exactly, per packing, with the load at the surface, so the analysis must
find it (and must find the load at the footing's base wrong at O).
"""

import json
import sys
from pathlib import Path

import numpy as np
from scipy import integrate

from granular.io.ensemble_dataset import EnsembleWriter
from granular.scene import ATTRIBUTE as SCENE_ATTRIBUTE
from granular.scene import Scene, control_points

TRUTH = {
    "H": 0.46,
    "gamma": 2.05e4,
    "K0": 0.55,
    "rho": 2600.0,
    "g": 9.81,
    "L": 1.0,
    "vc": 2.5e-5,
    "a": 0.0225,
    "p": 44400.0,
    "b_over_P": 0.3,
}
SETTLEMENT = 0.03  # footing base below the packing's surface (m); the load level "base" sits there

SCENES = {
    "case1": {"case": 1, "points": {"O": [0.0, 0.10]}, "mirror": False, "loading": False},
    "case2": {
        "case": 2,
        "points": {"O": [0.0, 0.35], "A": [0.08, 0.35], "B": [0.15, 0.35]},
        "mirror": True,
        "loading": True,
    },
}


def flamant_strip(x, h, h_surface, p, a, x0=0.0):
    """Strip load p on |ξ − x₀| < a at height h_surface, at (x, h) below it: 2×2 tensor in (x, h-up)."""
    zp = h_surface - h
    out = np.empty((2, 2))
    for i, j in ((0, 0), (1, 1), (0, 1)):

        def integrand(xi, i=i, j=j):
            n = np.array([x - xi, h - h_surface])
            r2 = n @ n
            return 2 * p * zp / (np.pi * r2 * r2) * n[i] * n[j]

        out[i, j] = integrate.quad(integrand, x0 - a, x0 + a, epsabs=1e-12 * p, epsrel=1e-10, limit=200)[0]
    out[1, 0] = out[0, 1]
    return out


def packing_stress(x, h, H, gamma, K0, p=0.0, a=0.0, x0=0.0):
    """Gravity + strip load (at the surface H) at (x, h): 2×2 tensor (Pa) in (x, h-up)."""
    zp = max(H - h, 0.0)
    T = np.array([[K0 * gamma * zp, 0.0], [0.0, gamma * zp]])
    if p:
        T = T + flamant_strip(x, h, H, p, a, x0)
    return T


def draw_tensors(rng, T_cont, n, b_over_P):
    """n sample tensors whose principal-frame components follow the hypothesis around T_cont
    (extensive, J/m); principal axes from numpy.linalg.eigh."""
    w, v = np.linalg.eigh(T_cont)  # ascending: w[0] = σ₃ (e₃ = v[:, 0]), w[1] = σ₁
    s3, s1 = w
    e3, e1 = v[:, 0], v[:, 1]
    t11 = rng.exponential(s1, n)
    t33 = rng.exponential(s3, n)
    t13 = rng.laplace(0.0, b_over_P * 0.5 * (s1 + s3), n)
    return (
        t11[:, None, None] * np.outer(e1, e1)
        + t33[:, None, None] * np.outer(e3, e3)
        + t13[:, None, None] * (np.outer(e1, e3) + np.outer(e3, e1))
    )


def make_extract(rng, seed, measurement, loading, fail=False):
    t = TRUTH
    meta = {
        "dt": 1e-6,
        "stages": [{"iterations": 1000, "sim_time": 1e-3}],
        "timing": {"total": {"wall_s": 10.0 + seed, "cpu_s": 9.0 + rng.uniform(0, 2)}},
        "n_particles": 5000,
        "max_overlap_ratio": 1e-3,
        "unbalanced_force": 1e-3,
        "kinetic_energy": 1e-9,
        "yade_version": "synthetic",
        "config_hash": "synthetic",
    }
    if fail:
        return {"seed": seed, "status": "failed", "cause": "guard: synthetic failure", "meta": meta}
    H = t["H"] + rng.normal(0, 0.003)
    gamma = t["gamma"] * t["H"] / H * (1 + rng.normal(0, 0.002))  # γH ≈ weight / L: corr(H, γ) ≈ −0.96
    K0 = t["K0"] + rng.normal(0, 0.01)
    x0, force = rng.normal(0, 0.0005), 2 * t["a"] * t["p"] * (1 + rng.normal(0, 0.01))
    p = force / (2 * t["a"]) if loading else 0.0
    if loading:
        meta["footing"] = {
            "force": [0.0, force],
            "x_center": x0,
            "bottom_h": H - SETTLEMENT,
            "start_bottom_h": H,
            "settlement": SETTLEMENT,
        }
    points = {}
    for name, px, ph, sign in control_points(measurement):
        T_c = packing_stress(px, ph, H, gamma, K0, p, t["a"], x0)
        ext = draw_tensors(rng, T_c * t["vc"], 1, t["b_over_P"])[0]
        area = 1e-4 * rng.uniform(0.8, 1.2)
        points[name] = {
            "x": px,
            "h": ph,
            "mirror_sign": sign,
            "grain": int(rng.integers(0, 5000)),
            "cell_area": area,
            "extensive_stress": ext.tolist(),
            "cell_stress": (ext / t["vc"]).tolist(),
        }
    hb = np.arange(0.01, 0.48, 0.02)
    q = force / t["L"] if loading else 0.0
    # the unloaded profile (the fit's input); the loaded one (a diagnostic) adds the load spread evenly
    szz = np.where(hb < H, gamma * (H - hb) + rng.normal(0, 30, hb.size), 0.0)
    sxx = np.where(hb < H, K0 * gamma * (H - hb) + rng.normal(0, 30, hb.size), 0.0)
    fit = {
        "H": H,
        "H_se": 0.001,
        "gamma": gamma,
        "gamma_se": 50.0,
        "porosity": 1 - gamma / (t["rho"] * t["g"]),
        "porosity_se": 0.002,
        "porosity_disks": 1 - gamma / (t["rho"] * t["g"]) + 0.002,
        "r2": 0.999,
        "K0": K0,
    }
    out = {
        "seed": seed,
        "status": "ok",
        "cause": "",
        "meta": meta,
        "points": points,
        "fit": fit,
        "force_balance_error": 1e-4,
        "surface_h": H,
        "profile": {"h": hb.tolist(), "sigma_xx": sxx.tolist(), "sigma_zz": szz.tolist()},
    }
    if loading:
        out["loaded_profile"] = {
            "h": hb.tolist(),
            "sigma_xx": (sxx + q * (hb < H)).tolist(),
            "sigma_zz": (szz + q * (hb < H)).tolist(),
        }
    return out


def measurement_of(spec, packing_sample=False):
    m = {
        "control_volume": TRUTH["vc"],
        "points": spec["points"],
        "mirror": spec["mirror"],
        "profile": {"bin_height": 0.02, "wall_clearance": 0.05, "floor_clearance": 0.03, "surface_clearance": 0.05},
    }
    if packing_sample:
        m["packing_sample"] = {"point": "O", "band_half_height": 0.01, "wall_clearance": 0.5}
    return m


def write_ensemble(path, scene, n_runs=200, seed=0, failed=(3,), packing_sample=0):
    """Write a synthetic ensemble.nc for scene "case1" or "case2" of SCENES; returns the path.
    packing_sample > 0 adds that many packing-sample rows (Case 1 style) to the first run."""
    spec = SCENES[scene]
    measurement = measurement_of(spec, packing_sample > 0)
    rng = np.random.default_rng(seed)
    t = TRUTH
    simulation = {"box_width": t["L"], "density": t["rho"], "gravity": t["g"], "mean_diameter": 0.01}
    if spec["loading"]:
        simulation["loading"] = {"footing_width": 2 * t["a"], "surface_load": t["p"], "friction_deg": 30.0}
    attrs = {
        "format": "ensemble-2",
        "scene": scene,
        "case": spec["case"],
        "packages": "{}",
        "created": "synthetic",
        "control_volume": t["vc"],
        "density": t["rho"],
        "gravity": t["g"],
        "box_width": t["L"],
        "mean_diameter": 0.01,
        "simulation_config": json.dumps(simulation),
        "measurement_config": json.dumps(measurement),
    }
    attrs[SCENE_ATTRIBUTE] = Scene.from_config(scene, spec["case"], simulation, measurement).to_json()
    writer = EnsembleWriter(str(path), control_points(measurement), attrs)
    try:
        for i in range(n_runs):
            extract = make_extract(rng, i + 1, measurement, spec["loading"], fail=(i + 1) in failed)
            if i == 0 and packing_sample and extract["status"] == "ok":
                fit = extract["fit"]
                T_c = packing_stress(0.0, 0.10, fit["H"], fit["gamma"], fit["K0"]) * t["vc"]
                ext = draw_tensors(rng, T_c, packing_sample, t["b_over_P"])
                extract["sample"] = {
                    "x": rng.uniform(-0.4, 0.4, packing_sample).tolist(),
                    "h": rng.uniform(0.09, 0.11, packing_sample).tolist(),
                    "extensive_stress": ext.tolist(),
                }
            writer.add(extract)
    finally:
        writer.close()
    return path


if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    for name in SCENES:
        (out / name).mkdir(parents=True, exist_ok=True)
        print(write_ensemble(out / name / "ensemble.nc", name))
