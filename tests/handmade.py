"""Hand-made packings in the run-file format (yade/FORMAT.md), for tests that need no YADE."""

import json

import numpy as np


def lattice_run(columns=10, rows=8, diameter=0.01, seed=1, stress_scale=1.0):
    """Square lattice of equal disks filling a box of width columns·D, floor at 0, x centred."""
    width = columns * diameter
    ix, iz = np.meshgrid(np.arange(columns), np.arange(rows))
    x = (ix.ravel() + 0.5) * diameter - width / 2
    h = (iz.ravel() + 0.5) * diameter
    n = len(x)
    r = np.full(n, diameter / 2)
    depth = rows * diameter - h
    stress = np.zeros((n, 2, 2))
    stress[:, 1, 1] = stress_scale * depth * diameter**2  # Σ_zz grows with depth
    stress[:, 0, 0] = 0.5 * stress[:, 1, 1]
    meta = {
        "format_version": 2,
        "status": "ok",
        "seed": seed,
        "scene": "handmade",
        "config_hash": "0",
        "yade_version": "none",
        "n_particles": n,
        "box": {"x_min": -width / 2, "x_max": width / 2, "floor_h": 0.0},
        "dt": 1e-5,
        "stages": [
            {"name": "deposition", "iterations": 10, "sim_time": 1e-4, "unbalanced_force": 0.0, "kinetic_energy": 0.0}
        ],
        "unbalanced_force": 0.0,
        "kinetic_energy": 0.0,
        "total_weight": 1.0,
        "reactions": {"floor": [0.0, -1.0], "left_wall": [0.0, 0.0], "right_wall": [0.0, 0.0]},
        "max_overlap_ratio": 0.0,
        "friction_deg": 30.0,
        "timing": {"total": {"wall_s": 1.0, "cpu_s": 1.0}},
    }
    return {
        "meta": np.array(json.dumps(meta)),
        "id": np.arange(n, dtype=np.int64),
        "x": x,
        "h": h,
        "r": r,
        "stress": stress,
        "n_contacts": np.full(n, 4, dtype=np.int32),
    }


def write_run(path, arrays):
    with open(path, "wb") as f:
        np.savez(f, **arrays)
    return path
