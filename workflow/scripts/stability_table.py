"""Rule stability_table: one row per (scene, seed) of the stability matrix with its numbers and checks.

A finished run passes when: force balance < 1 %, KE/(W·D) below the scene's equilibrium threshold,
max overlap/r below its guard, dt = safety · dt_factor · sqrt(m_min/k_max) from the run's own radii
(so dt ∝ E^-1/2), and in Case 2 the footing load within 1 % of 2a·p. A failed run is a "clear failure"
when the scene recorded a guard or not-converged exit with a non-empty cause.

Each scene states the verdict it must get (`expect:`, default `pass`: every physically valid input
must finish and pass; only a case built to fail expects a guard or not-converged stop). `expected`
and `as_expected` compare (a mismatch also starts the verdict with "NOT AS EXPECTED"), and the log
ends with the matrix's result: a NaN guard on a valid input (issue 17: equal disks) is a failure of
the matrix, not a stability verdict.
"""
import csv
import math
import sys
from pathlib import Path

import numpy as np
import xarray as xr

sys.path.insert(0, str(Path(__file__).resolve().parent))
from granular.benchmark import simulate_benchmark  # noqa: E402
from granular.runfile import read_run  # noqa: E402
from granular.smk import start  # noqa: E402

FORCE_BALANCE = 0.01
FOOTING_LOAD = 0.01
DT_RTOL = 1e-9
COLUMNS = ["case", "scene_case", "seed", "E", "phi_deg", "spread", "p", "load_factor", "N", "dt", "dt_expected",
           "dt_sqrtE", "steps", "wall_s", "cpu_s", "max_overlap_ratio", "overlap_limit", "force_balance_error",
           "ke_ratio", "ke_limit", "unbalanced_force", "footing_load_error", "footing_bottom_h", "outcome",
           "cause", "checks_passed", "failed_checks", "verdict", "expected", "as_expected"]


def expected_verdict(cfg):
    expect = cfg.get("expect", "pass")
    return "pass" if expect == "pass" else f"clear failure ({expect})"


def expected_dt(sim, r):
    m_min = sim["density"] * math.pi * float(r.min()) ** 2
    k_max = sim["young_modulus"] * float(r.max()) * max(1.0, sim["stiffness_ratio"])
    return sim["time_step"]["safety_factor"] * sim["testing"]["dt_factor"] * math.sqrt(m_min / k_max)


def checks(row, sim, case):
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


def scene_rows(scene_dir, cfg, ds, p_ref):
    scene = scene_dir.name      # scene_dir: results/<study>/<scene>, the folder of its ensemble.nc
    sim, case = cfg["simulation"], cfg["case"]
    loading = sim.get("loading")
    p = loading["surface_load"] if loading else math.nan
    for seed in ds["run"].values:
        run_ds = ds.sel(run=seed)
        run = read_run(scene_dir / "runs" / f"{int(seed)}.npz")
        ok = str(run_ds["status"].values) == "ok"
        row = {"case": scene, "scene_case": case, "seed": int(seed), "E": sim["young_modulus"],
               "phi_deg": loading["friction_deg"] if loading else sim["deposition"]["friction_deg"],
               "spread": sim["diameter_spread"], "p": p, "load_factor": p / p_ref if loading else math.nan,
               "N": sim["n_particles"], "overlap_limit": sim["guards"]["max_overlap_ratio"],
               "ke_limit": sim["equilibrium"]["kinetic_energy"],
               "outcome": "ok" if ok else "failed", "cause": str(run_ds["cause"].values)}
        for name, var in (("dt", "dt"), ("steps", "iterations"), ("wall_s", "wall_time"), ("cpu_s", "cpu_time"),
                          ("max_overlap_ratio", "max_overlap_ratio"), ("force_balance_error", "force_balance_error"),
                          ("unbalanced_force", "unbalanced_force"), ("footing_bottom_h", "footing_bottom_h")):
            row[name] = float(run_ds[var])
        if ok:
            row["N"] = int(run_ds["n_particles"])
            row["dt_expected"] = expected_dt(sim, run.r)
            row["dt_sqrtE"] = row["dt"] * math.sqrt(sim["young_modulus"])
            weight = run.meta["total_weight"]
            row["ke_ratio"] = float(run_ds["kinetic_energy"]) / (weight * sim["mean_diameter"])
            if loading:
                target = loading["footing_width"] * loading["surface_load"]
                row["footing_load_error"] = abs(float(run_ds["footing_force"]) - target) / target
            failed = checks(row, sim, case)
            row["checks_passed"] = not failed
            row["failed_checks"] = ";".join(failed)
            row["verdict"] = "pass" if not failed else "CHECK FAILED: " + ", ".join(failed)
        else:
            row.update(simulate_benchmark(scene_dir, int(seed)))
            clear = bool(row["cause"].strip()) and run.meta.get("exit_code") in (3, 4)
            row["checks_passed"] = ""
            row["verdict"] = f"clear failure ({run.meta.get('kind')})" if clear else "UNCLEAR FAILURE"
        row["expected"] = expected_verdict(cfg)
        row["as_expected"] = row["verdict"] == row["expected"]
        if not row["as_expected"]:
            row["verdict"] = f"NOT AS EXPECTED: {row['verdict']}"
        yield row


def main(sm):
    log = start(sm)
    scenes = sm.params.scenes
    loads = [c["simulation"]["loading"]["surface_load"] for c in scenes.values() if "loading" in c["simulation"]]
    p_ref = min(loads) if loads else math.nan
    rows = []
    for path in sm.input.ensembles:
        scene_dir = Path(path).parent
        with xr.open_dataset(path) as ds:
            rows.extend(scene_rows(scene_dir, scenes[scene_dir.name], ds, p_ref))
    with open(sm.output.table, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS, restval="")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) and np.isfinite(v) else
                                 "" if isinstance(v, float) else v) for k, v in row.items()})
    for row in rows:
        log.info("%s seed %s: %s %s (expected %s)", row["case"], row["seed"], row["verdict"], row["cause"],
                 row["expected"])
    wrong = [f"{row['case']} seed {row['seed']}: {row['verdict']} (expected {row['expected']})"
             for row in rows if not row["as_expected"]]
    if wrong:
        log.error("stability matrix FAILED: %d of %d runs not as expected: %s", len(wrong), len(rows),
                  "; ".join(wrong))
    else:
        log.info("stability matrix passed: all %d runs as expected", len(rows))


main(snakemake)  # noqa: F821
