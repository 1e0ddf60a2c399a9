"""The stability matrix (rule stability_table, config/stability.yaml): one row per (scene,
seed) with its numbers and checks.

A finished run passes when: force balance < 1 %, KE/(W·D) below the scene's equilibrium threshold,
max overlap/r below its guard, dt equal to the scene's own time step (yade/disks.py time_step) for
the run's own radii (so dt ∝ E^-1/2), and in Case 2 the footing load within 1 % of 2a·p. A failed
run is a "clear failure" when the scene recorded a guard or not-converged exit with a non-empty cause.

Each scene states the verdict it must get (`expect:`, default `pass`: every physically valid input
must finish and pass; only a case built to fail expects a guard or not-converged stop). `expected`
and `as_expected` compare (a mismatch also starts the verdict with "NOT AS EXPECTED"); a NaN guard on
a valid input (equal disks, before the drop-and-roll fix) is a failure of the matrix, not a stability verdict.
"""

import math

from granular.checkout import yade_module
from granular.scene import Footing

FORCE_BALANCE = 0.01
FOOTING_LOAD = 0.01
DT_RTOL = 1e-9
COLUMNS = [
    "case",
    "scene_case",
    "seed",
    "E",
    "phi_deg",
    "spread",
    "p",
    "load_factor",
    "N",
    "dt",
    "dt_expected",
    "dt_sqrtE",
    "steps",
    "wall_s",
    "cpu_s",
    "max_overlap_ratio",
    "overlap_limit",
    "force_balance_error",
    "ke_ratio",
    "ke_limit",
    "unbalanced_force",
    "footing_load_error",
    "footing_bottom_h",
    "outcome",
    "cause",
    "checks_passed",
    "failed_checks",
    "verdict",
    "expected",
    "as_expected",
]


def expected_dt(sim, r):
    """The time step the scene sets for radii r (yade/disks.py time_step; the "safety" mode: "pwave"
    needs YADE's bodies)."""
    return float(yade_module("disks").time_step(sim, r))


def expected_verdict(cfg):
    expect = cfg.get("expect", "pass")
    return "pass" if expect == "pass" else f"clear failure ({expect})"


def failed_checks(row, case):
    """The names of the checks a finished run's row fails."""
    failed = []
    if not row["force_balance_error"] < FORCE_BALANCE:
        failed.append("force balance")
    if not row["ke_ratio"] < row["ke_limit"]:
        failed.append("kinetic energy")
    if not row["max_overlap_ratio"] < row["overlap_limit"]:
        failed.append("overlap")
    if not abs(row["dt"] / row["dt_expected"] - 1.0) < DT_RTOL:
        failed.append("dt")
    if case == 2 and not row["footing_load_error"] < FOOTING_LOAD:
        failed.append("footing load")
    return failed


ENSEMBLE_VALUES = {  # row column → ensemble.nc variable
    "dt": "dt",
    "steps": "iterations",
    "wall_s": "wall_time",
    "cpu_s": "cpu_time",
    "max_overlap_ratio": "max_overlap_ratio",
    "force_balance_error": "force_balance_error",
    "unbalanced_force": "unbalanced_force",
    "footing_bottom_h": "footing_bottom_h",
}


def scene_rows(scene, cfg, ds, runs, benchmarks, p_ref):
    """The rows of one scene. cfg: its case, expect and simulation; ds: its ensemble.nc; runs and
    benchmarks: seed → its run file (runfile.Run) and its simulate benchmark (benchmark.read_benchmark);
    p_ref: the smallest surface load of the matrix (the load factor's unit)."""
    sim, case = cfg["simulation"], cfg["case"]
    loading = sim.get("loading")
    footing = Footing.from_loading(loading) if loading else None
    p = loading["surface_load"] if loading else math.nan
    for seed in (int(s) for s in ds["run"].values):
        run_ds, run = ds.sel(run=seed), runs[seed]
        ok = str(run_ds["status"].values) == "ok"
        row = {
            "case": scene,
            "scene_case": case,
            "seed": seed,
            "E": sim["young_modulus"],
            "phi_deg": loading["friction_deg"] if loading else sim["deposition"]["friction_deg"],
            "spread": sim["diameter_spread"],
            "p": p,
            "load_factor": p / p_ref if loading else math.nan,
            "N": sim["n_particles"],
            "overlap_limit": sim["guards"]["max_overlap_ratio"],
            "ke_limit": sim["equilibrium"]["kinetic_energy"],
            "outcome": "ok" if ok else "failed",
            "cause": str(run_ds["cause"].values),
        }
        row.update({name: float(run_ds[var]) for name, var in ENSEMBLE_VALUES.items()})
        if ok:
            row["N"] = int(run_ds["n_particles"])
            row["dt_expected"] = expected_dt(sim, run.r)
            row["dt_sqrtE"] = row["dt"] * math.sqrt(sim["young_modulus"])
            row["ke_ratio"] = float(run_ds["kinetic_energy"]) / (run.meta["total_weight"] * sim["mean_diameter"])
            if loading:
                target = footing.target_force
                row["footing_load_error"] = abs(float(run_ds["footing_force"]) - target) / target
            failed = failed_checks(row, case)
            row["checks_passed"] = not failed
            row["failed_checks"] = ";".join(failed)
            row["verdict"] = "pass" if not failed else "CHECK FAILED: " + ", ".join(failed)
        else:
            row.update(benchmarks[seed])
            clear = bool(row["cause"].strip()) and run.meta.get("exit_code") in (3, 4)
            row["checks_passed"] = ""
            row["verdict"] = f"clear failure ({run.meta.get('kind')})" if clear else "UNCLEAR FAILURE"
        row["expected"] = expected_verdict(cfg)
        row["as_expected"] = row["verdict"] == row["expected"]
        if not row["as_expected"]:
            row["verdict"] = f"NOT AS EXPECTED: {row['verdict']}"
        yield row


def reference_load(scenes):
    """The smallest surface load over the matrix's Case 2 scenes (NaN without one)."""
    loads = [c["simulation"]["loading"]["surface_load"] for c in scenes.values() if "loading" in c["simulation"]]
    return min(loads) if loads else math.nan


def not_as_expected(rows):
    """One line per run whose verdict is not the one its scene expects."""
    return [
        f"{row['case']} seed {row['seed']}: {row['verdict']} (expected {row['expected']})"
        for row in rows
        if not row["as_expected"]
    ]
