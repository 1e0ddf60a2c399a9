"""The footing's state over a Case 2 ensemble: settlement at the stop, actual load and position, and the
bearing regime they indicate (analysis/scene.py's docstring has the conventions)."""

import numpy as np

from granular.physics import continuum
from granular.scene import Scene
from granular.stats import sample_stats


def settlement_summary(ds, ok, level=0.95):
    """Case 2's footing settlement (footing_start_h − footing_bottom_h) and the start surface, over
    the ok runs: mean, sd, median and the central `level` quantile range; None when ensemble.nc does
    not carry the variables or no run has a footing (Case 1)."""
    if "settlement" not in ds or not np.isfinite(np.asarray(ds["settlement"].values[ok], float)).any():
        return None
    out = {}
    D = float(ds.attrs.get("mean_diameter", float("nan")))
    for k in ("settlement", "footing_start_h", "footing_bottom_h"):
        if k in ds:
            v = np.asarray(ds[k].values[ok], float)
            v = v[np.isfinite(v)]
            q = np.quantile(v, [(1 - level) / 2, 0.5, (1 + level) / 2]) if len(v) else [float("nan")] * 3
            out[k] = {
                "n": int(len(v)),
                "mean": float(np.mean(v)) if len(v) else float("nan"),
                "sd": float(np.std(v, ddof=1)) if len(v) > 1 else float("nan"),
                "median": float(q[1]),
                "interval": [float(q[0]), float(q[2])],
                "min": float(np.min(v)) if len(v) else float("nan"),
                "max": float(np.max(v)) if len(v) else float("nan"),
            }
    out["mean_over_D"] = out["settlement"]["mean"] / D if D > 0 else float("nan")
    out["bearing"] = bearing_regime(ds, ok, out["settlement"]["mean"])
    return out


def footing_state(ds, ok, level=0.95):
    """Case 2: the footing protocol (approach, push speed) and the state the runs ended in: the
    actual load F/2a (kPa) and its ratio to the target, the grains' kinetic energy and unbalanced
    force at the end (approach until_force: at the first reach of 2a·p, or after the hold under it
    with after_first_reach hold; not at rest)."""
    footing = Scene.of_dataset(ds).footing
    force = np.asarray(ds["footing_force"].values[ok], float)
    return {
        "approach": footing.approach,
        "push_speed": footing.push_speed,
        "after_first_reach": footing.after_first_reach,
        "load_kpa": sample_stats.sample_mean(force / footing.width / 1e3, level),
        "load_over_target": sample_stats.sample_mean(force / footing.target_force, level),
        "kinetic_energy": sample_stats.sample_mean(np.asarray(ds["kinetic_energy"].values[ok], float), level),
        "unbalanced_force": sample_stats.sample_mean(np.asarray(ds["unbalanced_force"].values[ok], float), level),
    }


def bearing_regime(ds, ok, settlement):
    """Which regime the footing is in: the surface load against the strip's bearing capacity
    (continuum.bearing_capacity) with the packing's mean γ and the contact friction φ₁ (an upper
    bound of the packing's own friction angle only for loose packings: dense ones mobilise more),
    at the surface and at the mean settlement's embedment."""
    footing = Scene.of_dataset(ds).footing
    if footing is None:
        return None
    gamma = float(np.nanmean(ds["gamma"].values[ok]))
    B, p, phi = footing.width, footing.surface_load, footing.friction_deg
    q0 = float(continuum.bearing_capacity(gamma, B, phi))
    qs = float(continuum.bearing_capacity(gamma, B, phi, settlement)) if np.isfinite(settlement) else float("nan")
    phi_needed = [float(f) for f in np.arange(20.0, 50.01, 0.5) if continuum.bearing_capacity(gamma, B, f) >= p]
    return {
        "phi_deg": phi,
        "gamma": gamma,
        "q_ult_surface": q0,
        "load_over_q_ult_surface": p / q0,
        "q_ult_at_settlement": qs,
        "phi_to_carry_at_surface_deg": phi_needed[0] if phi_needed else None,
        "regime": "bearing failure (p > q_ult at the surface)" if p > q0 else "below the bearing capacity",
    }


def footing_state_columns(state):
    """The scenes table's footing-protocol columns (empty/NaN in Case 1)."""
    state = state or {}
    speed = state.get("push_speed")
    protocol = state.get("approach") or ""  # Case 1: no footing
    if speed is not None:
        protocol = f"{protocol} {100 * speed:g} cm/s, {state['after_first_reach']}"
    mean = {k: (state.get(k) or {}).get("mean", float("nan")) for k in ("load_kpa", "kinetic_energy")}
    return {
        "footing_protocol": protocol,
        "footing_load_kpa": mean["load_kpa"],
        "kinetic_energy_end": mean["kinetic_energy"],
    }
