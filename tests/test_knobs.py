"""workflow/scripts/knob_study.py run for real (rule `knobs`) on smoke-sized knob scenes, its table
checked against the ensembles recomputed here: each knob's group (the scenes that differ from
knob_default in that knob only, plus knob_default), sorted by value with the smallest as reference;
mean and SE per scene from the gathered values, the CPU time per run from the run files (finished
runs) or the Snakemake benchmark (failed runs); |Δ|/SE against the reference."""

import csv
import json
import math

import numpy as np
import pytest
import xarray as xr

from granular.io.runfile import read_run
from workflow_util import smoke_config, snakemake, write_config

SEEDS = 2


def knob_config():
    """knob_default (smoke's case1 at N = 150) and three one-knob variants: the time-step safety factor
    lower, the damping higher, and a kinetic-energy threshold whose runs all diverge (dt × 50, a test
    knob that is not one of the study's), so that one setting has only failed runs."""
    config = smoke_config()
    config["study"] = "knobs_smoke"
    base = config["scenes"]["case1"]
    base["seeds"]["count"] = SEEDS
    base["simulation"].update(
        n_particles=150,
        time_step={"safety_factor": 0.5},
        equilibrium={"unbalanced_force": 0.01, "kinetic_energy": 1.0e-6},
    )
    base["simulation"]["deposition"]["damping"] = 0.2

    def variant(**blocks):
        scene = json.loads(json.dumps(base))
        for block, values in blocks.items():
            scene["simulation"].setdefault(block, {}).update(values)
        return scene

    config["scenes"] = {
        "knob_default": base,
        "knob_safety_0p3": variant(time_step={"safety_factor": 0.3}),
        "knob_damping_0p4": variant(deposition={"damping": 0.4}),
        "knob_kinetic_1em5": variant(equilibrium={"kinetic_energy": 1.0e-5}, testing={"dt_factor": 50.0}),
    }
    config["analysis"] = {"application": {"scene": "knob_default"}}
    config["studies"] = {"knobs": {"default": "knob_default", "scenes": list(config["scenes"])}}
    return config


def expected_stats(scene_dir):
    with xr.open_dataset(scene_dir / "ensemble.nc") as ds:
        status = ds["status"].values
        ok = status == "ok"
        values = {
            "porosity": ds["porosity"].values[ok],
            "K0": ds["K0"].values[ok],
            "sigma_zz_O": ds["extensive_stress"].sel(point="O", component="zz").values[ok],
        }
        runs = [int(r) for r in ds["run"].values]
    cpu = []
    for seed, good in zip(runs, ok, strict=True):
        if good:
            cpu.append(read_run(scene_dir / "runs" / f"{seed}.npz").meta["timing"]["total"]["cpu_s"])
        else:
            rows = list(csv.DictReader((scene_dir / "benchmarks" / "simulate" / f"{seed}.tsv").open(), delimiter="\t"))
            cpu.append(float(rows[-1]["cpu_time"]))
    out = {"n_ok": int(ok.sum()), "n_failed": int((~ok).sum()), "cpu_mean": float(np.mean(cpu))}
    for name, v in values.items():
        out[f"{name}_mean"] = float(np.mean(v)) if len(v) else math.nan
        out[f"{name}_se"] = float(np.std(v, ddof=1) / np.sqrt(len(v))) if len(v) > 1 else math.nan
    return out


def close(got, want):
    """The table prints %.6g."""
    got = float(got)
    if math.isnan(want):
        return math.isnan(got)
    return got == pytest.approx(want, rel=1e-5, abs=1e-12)


def test_knob_study_table_on_smoke_scenes(tmp_path):
    configfile = write_config(tmp_path / "knobs.yaml", knob_config())
    snakemake(tmp_path, "knobs", configfile=configfile)
    study = tmp_path / "results" / "knobs_smoke"
    assert (study / "figures" / "knobs.png").stat().st_size > 0
    rows = list(csv.DictReader((study / "tables" / "knobs.csv").open()))
    # the groups: every knob with a variant, the tightest (smallest) setting first as the reference;
    # unbalanced_force has no variant here, so no rows
    want_order = [
        ("safety_factor", "knob_safety_0p3", 0.3),
        ("safety_factor", "knob_default", 0.5),
        ("kinetic_energy", "knob_default", 1e-6),
        ("kinetic_energy", "knob_kinetic_1em5", 1e-5),
        ("damping", "knob_default", 0.2),
        ("damping", "knob_damping_0p4", 0.4),
    ]
    assert [(r["knob"], r["scene"]) for r in rows] == [w[:2] for w in want_order], rows
    stats = {
        scene: expected_stats(study / scene)
        for scene in ("knob_default", "knob_safety_0p3", "knob_damping_0p4", "knob_kinetic_1em5")
    }
    assert stats["knob_kinetic_1em5"]["n_ok"] == 0 and stats["knob_kinetic_1em5"]["n_failed"] == SEEDS
    assert all(stats[s]["n_ok"] == SEEDS for s in ("knob_default", "knob_safety_0p3", "knob_damping_0p4"))
    for row, (knob, scene, value) in zip(rows, want_order, strict=True):
        reference = next(w[1] for w in want_order if w[0] == knob)
        assert row["reference"] == reference and close(row["value"], value), row
        assert row["is_default"] == str(scene == "knob_default"), row
        for key, want in stats[scene].items():
            assert close(row[key], want), (scene, key, row[key], want)
        for q in ("porosity", "K0", "sigma_zz_O"):
            delta = stats[scene][f"{q}_mean"] - stats[reference][f"{q}_mean"]
            se = math.hypot(stats[scene][f"{q}_se"], stats[reference][f"{q}_se"])
            assert close(row[f"{q}_delta"], delta), (scene, q, row)
            assert close(row[f"{q}_delta_over_se"], 0.0 if scene == reference else abs(delta) / se), (scene, q, row)
    # the CPU cost of the diverged setting is what its runs were paid for, not NaN
    assert float(next(r for r in rows if r["scene"] == "knob_kinetic_1em5")["cpu_mean"]) > 0
