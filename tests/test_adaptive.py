"""Adaptive ensembles: a scene with a `target:` grows batch by batch until the relative SE
of its ensemble means is at the target or it reaches max_count. The decision rule on hand-made runs
against an SE computed independently (scipy.stats.sem); then real Snakemake + YADE runs of smoke's
case1 scene: a loose target stops after the first or second batch; a strict one continues from
there to max_count without redoing a run; a changed target reruns no packing; every decision the
pipeline wrote is the decision rule applied to the runs it counted; a run SIGKILLed between batches
and run again loses and recomputes nothing and ends with the same decisions and ensemble; failed
runs are counted, not used; bad target values are refused naming the key."""

import copy
import json
import math
import os
import re
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from scipy import stats

from granular.io.benchmark import read_benchmark
from granular.stats import stopping
from granular.studies import ensemble_planning
from workflow_util import (
    dry_run_jobs,
    file_states,
    group_members,
    simulate_jobs_in_log,
    smoke_config,
    snakemake,
    snakemake_command,
    wait_until,
    write_config,
)

STUDY = "adaptive_test"
SCENE = Path("results") / STUDY / "case1"
TARGETS = [
    f"{SCENE}/ensemble.nc",
    f"{SCENE}/target/trail.json",
    f"{SCENE}/figures/target_se.png",
    f"results/{STUDY}/tables/planning.csv",
    f"results/{STUDY}/summary.json",
]


# ---------------------------------------------------------------------------------------------- #
# the decision rule on hand-made runs
# ---------------------------------------------------------------------------------------------- #
def tensor(xx, zz, xz=0.0):
    return np.array([[xx, xz], [xz, zz]], float)


def ok_run(seed, **points):
    """A run record with the given points' (xx, zz, xz) extensive stress."""
    return {"seed": seed, "ok": True, "cause": "", "stress": {p: tensor(*v) for p, v in points.items()}}


def failed_run(seed):
    return {"seed": seed, "ok": False, "cause": "guard tripped", "stress": {}}


TARGET = {"relative_se": 0.2, "max_count": 10, "batch": 3, "points": ["O"], "components": ["zz", "xx"]}


@pytest.mark.quick
def test_the_decision_uses_the_standard_error_of_the_ok_runs():
    zz = [1.0, 2.5, 0.7, 1.9, 3.2]
    xx = [0.8, 1.1, 0.5, 1.4, 2.0]
    runs = [ok_run(s + 1, O=(x, z)) for s, (x, z) in enumerate(zip(xx, zz, strict=True))]
    runs.insert(2, failed_run(3))  # a failed run: counted, not used
    for i, run in enumerate(runs):
        run["seed"] = 1 + i
    target = dict(TARGET, relative_se=0.235)
    d = stopping.decide(runs, target, 1, 1)
    for q, values in zip(d["quantities"], (zz, xx), strict=True):
        want = stats.sem(values) / abs(np.mean(values))
        assert q["n"] == 5 and math.isclose(q["relative_se"], want, rel_tol=1e-12), (q, want)
        cv = np.std(values, ddof=1) / abs(np.mean(values))
        assert q["projected_count"] == math.ceil((cv / target["relative_se"]) ** 2)
    assert (d["n_runs"], d["n_ok"], d["n_failed"], d["failed_seeds"]) == (6, 5, 1, [3])
    # zz's relative SE is 0.249 (not met), xx's 0.222 (met): one quantity short of the target continues
    assert [q["met"] for q in d["quantities"]] == [False, True]
    assert not d["stop"] and d["reason"] == stopping.CONTINUE and d["worst"]["component"] == "zz"
    assert d["next_batch"] == {"first": 7, "count": 3}
    snapshot = copy.deepcopy(runs)
    d = stopping.decide(runs, dict(target, relative_se=0.25), 1, 1)
    assert d["stop"] and d["reason"] == stopping.STOP_TARGET and d["next_batch"] is None
    # a function of its inputs alone: it leaves them as they were, a copy of them gives the same
    # decision, and a changed value changes it (the last run's zz doubled: its SE is no longer met)
    assert all(
        a["seed"] == b["seed"]
        and a["stress"].keys() == b["stress"].keys()
        and all(np.array_equal(a["stress"][k], b["stress"][k]) for k in a["stress"])
        for a, b in zip(runs, snapshot, strict=True)
    )
    assert stopping.decide(copy.deepcopy(runs), dict(target, relative_se=0.25), 1, 1) == d
    changed = copy.deepcopy(runs)
    changed[-1]["stress"]["O"][1, 1] *= 2
    other = stopping.decide(changed, dict(target, relative_se=0.25), 1, 1)
    assert not other["stop"] and other["quantities"][0]["relative_se"] > d["quantities"][0]["relative_se"]


@pytest.mark.quick
def test_the_last_batch_is_cut_at_max_count_and_max_count_stops():
    runs = [ok_run(s, O=(1.0 + s % 3, 2.0 + s % 5)) for s in range(4, 12)]  # 8 runs, seeds 4–11
    strict = dict(TARGET, relative_se=0.01, max_count=9)
    d = stopping.decide(runs, strict, 4, 2)
    assert not d["stop"] and d["next_batch"] == {"first": 12, "count": 1}
    d = stopping.decide(runs + [ok_run(12, O=(1.0, 2.0))], strict, 4, 3)
    assert d["stop"] and d["reason"] == stopping.STOP_MAX_COUNT and d["next_batch"] is None
    with pytest.raises(ValueError, match="not 5"):
        stopping.decide(runs, strict, 5, 2)  # the runs are seeds 4…, not 5…


@pytest.mark.quick
def test_a_mirror_is_averaged_with_its_point_per_packing_and_failed_runs_give_no_value():
    a = [(1.0, 2.0, 0.3), (2.0, 4.0, 0.1), (0.5, 1.0, -0.2)]
    a_m = [(3.0, 1.0, -0.4), (1.0, 2.0, 0.2), (0.5, 3.0, 0.1)]
    runs = [ok_run(1 + i, A=p, A_m=m) for i, (p, m) in enumerate(zip(a, a_m, strict=True))] + [failed_run(4)]
    for component, k in (("xx", 0), ("zz", 1)):
        values = stopping.packing_values(runs, "A", component)
        want = [(p[k] + m[k]) / 2 for p, m in zip(a, a_m, strict=True)]
        assert np.allclose(values[:3], want) and np.isnan(values[3])
    # the shear flips sign at the mirror: the pooled value is the mean of σ_xz(A) and −σ_xz(A_m)
    assert np.allclose(
        stopping.packing_values(runs, "A", "xz")[:3], [(p[2] - m[2]) / 2 for p, m in zip(a, a_m, strict=True)]
    )
    d = stopping.decide(runs, dict(TARGET, points=["A"]), 1, 0)
    assert d["quantities"][0]["pooled"] and d["quantities"][0]["n"] == 3
    one = stopping.decide(runs[:1], dict(TARGET, points=["A"]), 1, 0)  # one value: no SE, not met
    assert all(not q["met"] and q["relative_se"] is not None and np.isnan(q["relative_se"]) for q in one["quantities"])
    assert not one["stop"]


@pytest.mark.quick
def test_the_running_relative_se_is_the_se_of_each_prefix():
    values = np.array([2.0, np.nan, 1.0, 4.0, 3.5, 0.2, 1.7])
    got = stopping.running_relative_se(values)
    for m in range(1, len(values) + 1):
        prefix = values[:m][np.isfinite(values[:m])]
        want = stats.sem(prefix) / abs(prefix.mean()) if len(prefix) > 1 else np.nan
        assert (np.isnan(got[m - 1]) and np.isnan(want)) or math.isclose(got[m - 1], want, rel_tol=1e-9), m


@pytest.mark.quick
def test_the_planning_rows_follow_from_the_cv_and_the_cpu_per_packing():
    runs = [ok_run(s, O=(1.0 + s, 3.0 - 0.4 * s)) for s in range(1, 5)] + [failed_run(5)]
    cpu = [10.0, 12.0, 11.0, 9.0, 3.0]  # the failed run's CPU counts in the cost
    rows = {r["component"]: r for r in ensemble_planning.scene_rows("s", 1, ["O"], runs, cpu)}
    zz = np.array([3.0 - 0.4 * s for s in range(1, 5)])
    cv = np.std(zz, ddof=1) / zz.mean()
    assert math.isclose(rows["zz"]["cv"], cv, rel_tol=1e-12)
    assert rows["zz"]["M_5pct"] == math.ceil((cv / 0.05) ** 2)
    assert math.isclose(rows["zz"]["core_hours_1pct"], math.ceil((cv / 0.01) ** 2) * 45.0 / 4 / 3600, rel_tol=1e-12)
    assert rows["zz"]["M_measured"] == 4 and rows["zz"]["n_failed"] == 1


# ---------------------------------------------------------------------------------------------- #
# real runs
# ---------------------------------------------------------------------------------------------- #
def adaptive_config(relative_se, max_count, batch=2, count=2):
    """smoke's case1 (N = 200, a few CPU-s a packing) alone, with a target."""
    config = smoke_config()
    config["study"] = STUDY
    scene = config["scenes"]["case1"]
    scene["seeds"] = {"first": 1, "count": count}
    scene["target"] = {"relative_se": relative_se, "max_count": max_count, "batch": batch}
    scene["gather"] = {"grains": False}
    config["scenes"] = {"case1": scene}
    return config


LOOSE = adaptive_config(relative_se=0.6, max_count=8)  # smoke case1's O: CV ≈ 0.7–1
STRICT = adaptive_config(relative_se=0.01, max_count=6)


def decisions(workdir):
    paths = sorted((workdir / SCENE / "target").glob("batch_*.json"), key=lambda p: int(p.stem.split("_")[1]))
    return [json.loads(p.read_text()) for p in paths]


def simulated_seeds(output):
    return sorted(int(j["wildcards"]["seed"]) for j in dry_run_jobs(output) if j["rule"] == "simulate")


def rules_run(output):
    return {j["rule"] for j in dry_run_jobs(output)}


def seed_files(workdir):
    """States of every run file and extract."""
    states = file_states(workdir / SCENE)
    return {k: v for k, v in states.items() if k.startswith(("runs/", "extract/"))}


def nothing_to_do(workdir, config, name, targets=TARGETS):
    result = snakemake(workdir, "-n", *targets, configfile=write_config(workdir / name, config))
    return "Nothing to be done" in result.stdout + result.stderr


@pytest.fixture(scope="module")
def history(tmp_path_factory):
    """One study through a loose target, then a strict one, then a stricter one (same stop)."""
    work = tmp_path_factory.mktemp("adaptive") / "work"
    out = {"work": work}
    loose = snakemake(work, *TARGETS, configfile=write_config(work.parent / "loose.yaml", LOOSE))
    out["loose"] = {
        "simulated": simulated_seeds(loose.stdout + loose.stderr),
        "decisions": decisions(work),
        "files": seed_files(work),
        "noop": nothing_to_do(work, LOOSE, "loose.yaml"),
    }
    time.sleep(1.0)  # a rewrite would show in the mtimes
    strict = snakemake(work, *TARGETS, configfile=write_config(work.parent / "strict.yaml", STRICT))
    out["strict"] = {
        "simulated": simulated_seeds(strict.stdout + strict.stderr),
        "decisions": decisions(work),
        "files": seed_files(work),
        "noop": nothing_to_do(work, STRICT, "strict.yaml"),
        "ensemble": xr.load_dataset(work / SCENE / "ensemble.nc"),
        "ensemble_state": file_states(work / SCENE)["ensemble.nc"],
    }
    time.sleep(1.0)
    stricter = adaptive_config(relative_se=0.005, max_count=6)
    again = snakemake(work, *TARGETS, configfile=write_config(work.parent / "stricter.yaml", stricter))
    out["stricter"] = {
        "rules": rules_run(again.stdout + again.stderr),
        "decisions": decisions(work),
        "files": seed_files(work),
        "ensemble_state": file_states(work / SCENE)["ensemble.nc"],
        "noop": nothing_to_do(work, stricter, "stricter.yaml"),
    }
    return out


def test_a_loose_target_stops_after_the_first_or_second_batch(history):
    loose = history["loose"]
    last = loose["decisions"][-1]
    assert len(loose["decisions"]) <= 2 and last["stop"] and last["reason"] == stopping.STOP_TARGET, last
    assert all(not d["stop"] for d in loose["decisions"][:-1])
    assert all(q["relative_se"] <= LOOSE["scenes"]["case1"]["target"]["relative_se"] for q in last["quantities"])
    seeds = list(range(1, last["n_runs"] + 1))
    assert loose["simulated"] == seeds  # exactly the batches the decisions asked for
    assert sorted(k for k in loose["files"] if k.startswith("runs/")) == sorted(f"runs/{s}.npz" for s in seeds)
    assert loose["noop"], "a rerun after the stop must have nothing to do"


def test_a_strict_target_continues_to_max_count_without_redoing_a_run(history):
    loose, strict = history["loose"], history["strict"]
    n_loose = loose["decisions"][-1]["n_runs"]
    last = strict["decisions"][-1]
    assert last["stop"] and last["reason"] == stopping.STOP_MAX_COUNT and last["n_runs"] == 6, last
    assert strict["simulated"] == list(range(n_loose + 1, 7))  # only the new seeds
    assert {k: strict["files"][k] for k in loose["files"]} == loose["files"]  # bytes and mtimes kept
    ds = strict["ensemble"]
    assert list(ds["run"].values) == list(range(1, 7)) and set(ds["status"].values) == {"ok"}
    assert strict["noop"]
    summary = json.loads((history["work"] / "results" / STUDY / "summary.json").read_text())
    assert summary["targets"]["case1"]["stopped"]["reason"] == stopping.STOP_MAX_COUNT
    assert [b["n_runs"] for b in summary["targets"]["case1"]["batches"]] == [2, 4, 6]


def test_a_changed_target_reruns_no_packing_extract_or_gather(history):
    stricter, strict = history["stricter"], history["strict"]
    assert "decide_batch" in stricter["rules"] and "target_trail" in stricter["rules"]
    assert not stricter["rules"] & {"simulate", "extract", "gather", "scene_config"}, stricter["rules"]
    assert stricter["files"] == strict["files"] and stricter["ensemble_state"] == strict["ensemble_state"]
    assert [d["target"]["relative_se"] for d in stricter["decisions"]] == [0.005] * 3
    assert stricter["noop"]


def test_every_decision_is_the_rule_applied_to_the_runs_it_counted(history):
    """Each decision the pipeline wrote, recomputed without the module: the relative SE of each target
    quantity by scipy.stats.sem over the ok runs of ensemble.nc it counted (seeds 1 … n_runs), the
    stop by the README's rule (every quantity at or below relative_se, else n_runs ≥ max_count, else
    the next `batch` seeds, cut at max_count)."""
    ds = history["strict"]["ensemble"]
    target = history["strict"]["decisions"][-1]["target"]
    assert [d["batch"] for d in history["strict"]["decisions"]] == [0, 1, 2]
    for d in history["strict"]["decisions"]:
        counted = ds.sel(run=list(range(1, d["n_runs"] + 1)))
        ok = counted["status"].values == "ok"
        assert (d["n_runs"], d["n_ok"], d["n_failed"]) == (len(ok), int(ok.sum()), int((~ok).sum()))
        met = []
        assert [(q["point"], q["component"]) for q in d["quantities"]] == [
            (p, c) for p in target["points"] for c in target["components"]
        ]
        for q in d["quantities"]:
            assert not q["pooled"]  # smoke's case1 has no mirror points
            values = counted["extensive_stress"].sel(point=q["point"], component=q["component"]).values[ok]
            want = stats.sem(values) / abs(np.mean(values))
            assert q["n"] == len(values) and math.isclose(q["relative_se"], want, rel_tol=1e-9), (q, want)
            assert q["met"] == (want <= target["relative_se"])
            met.append(q["met"])
        if all(met):
            assert d["stop"] and d["reason"] == stopping.STOP_TARGET and d["next_batch"] is None
        elif d["n_runs"] >= target["max_count"]:
            assert d["stop"] and d["reason"] == stopping.STOP_MAX_COUNT and d["next_batch"] is None
        else:
            count = min(target["batch"], target["max_count"] - d["n_runs"])
            assert not d["stop"] and d["next_batch"] == {"first": d["n_runs"] + 1, "count": count}


def test_the_trail_figure_and_planning_table_are_written(history):
    work = history["work"]
    trail = json.loads((work / SCENE / "target" / "trail.json").read_text())
    assert len(trail["running_relative_se"]["O zz"]) == 6 and len(trail["cumulative_cpu_s"]) == 6
    cpu = [read_benchmark(work / SCENE / "benchmarks" / "simulate" / f"{s}.tsv")["cpu_s"] for s in range(1, 7)]
    assert math.isclose(trail["stopped"]["cpu_s"], sum(cpu), rel_tol=1e-9)
    assert (work / SCENE / "figures" / "target_se.png").stat().st_size > 10_000
    import pandas as pd

    table = pd.read_csv(work / "results" / STUDY / "tables" / "planning.csv")
    row = table[(table["point"] == "O") & (table["component"] == "zz")].iloc[0]
    zz = history["strict"]["ensemble"]["extensive_stress"].sel(point="O", component="zz").values
    cv = np.std(zz, ddof=1) / abs(np.mean(zz))
    assert math.isclose(row["cv"], cv, rel_tol=1e-5)
    assert row["M_5pct"] == math.ceil((cv / 0.05) ** 2) and row["M_measured"] == 6
    assert math.isclose(row["core_hours_5pct"], row["M_5pct"] * sum(cpu) / 6 / 3600, rel_tol=1e-5)


DECIDED = re.compile(r"^Finished jobid: \d+ \(Rule: decide_batch\)", re.M)


def test_a_kill_between_batches_loses_and_recomputes_nothing(history, tmp_path):
    """SIGKILL to the whole Snakemake process group once the first decision exists, then the same
    command again: every run file and decision finished before the kill is kept (bytes and mtime),
    only the runs not finished are made, and the decisions and the ensemble equal those of the
    uninterrupted history (the same seeds give the same stop)."""
    work = tmp_path / "work"
    configfile = write_config(tmp_path / "strict.yaml", STRICT)
    command = snakemake_command(work, "--cores", "2", *TARGETS[:1], configfile=configfile)
    log_path = tmp_path / "killed.log"
    first_decision = work / SCENE / "target" / "batch_0.json"
    with open(log_path, "w") as log:
        first = subprocess.Popen(command, start_new_session=True, stdout=log, stderr=subprocess.STDOUT)

    def decided():
        assert first.poll() is None, "the run ended before the kill"
        return first_decision.exists() and DECIDED.search(log_path.read_text())

    assert wait_until(decided, 600), "no first decision"
    os.killpg(first.pid, signal.SIGKILL)
    first.wait()
    wait_until(lambda: not group_members(first.pid), 120)
    assert not group_members(first.pid), "processes of the killed run are still there"
    started, finished = simulate_jobs_in_log(log_path.read_text())
    done = {started[j] for j in finished}
    assert {1, 2} <= done and done != set(range(1, 7)), done
    # runs/<seed>.npz of the finished seeds only: a temporary a killed write left (.<seed>.npz.tmp-<pid>)
    # is no run file
    run_file = re.compile(r"^runs/(\d+)\.npz$")
    kept = {k: v for k, v in seed_files(work).items() if (m := run_file.match(k)) and int(m.group(1)) in done}
    decision_0 = file_states(work / SCENE / "target")["batch_0.json"]
    time.sleep(1.0)
    snakemake(work, "--unlock", configfile=configfile)
    rerun = snakemake(work, *TARGETS[:1], configfile=configfile)
    assert simulated_seeds(rerun.stdout + rerun.stderr) == sorted(set(range(1, 7)) - done)
    after = seed_files(work)
    assert {k: after[k] for k in kept} == kept
    assert {k for k in after if k.startswith("runs/")} == {f"runs/{s}.npz" for s in range(1, 7)}  # no debris
    assert file_states(work / SCENE / "target")["batch_0.json"] == decision_0
    assert decisions(work) == history["strict"]["decisions"]
    with xr.open_dataset(work / SCENE / "ensemble.nc") as ds:
        assert list(ds["run"].values) == list(range(1, 7))
        assert np.array_equal(ds["extensive_stress"].values, history["strict"]["ensemble"]["extensive_stress"].values)
    assert nothing_to_do(work, STRICT, "strict.yaml", TARGETS[:1])


def test_failed_runs_are_counted_and_the_decision_goes_on_to_max_count(tmp_path):
    config = adaptive_config(relative_se=0.5, max_count=4)
    config["scenes"]["case1"]["simulation"]["testing"] = {"dt_factor": 50.0}  # every run trips a guard
    snakemake(tmp_path, *TARGETS[:3], configfile=write_config(tmp_path / "unstable.yaml", config))
    got = decisions(tmp_path)
    assert [(d["n_runs"], d["n_failed"], d["stop"]) for d in got] == [(2, 2, False), (4, 4, True)]
    assert got[-1]["reason"] == stopping.STOP_MAX_COUNT and got[-1]["failed_seeds"] == [1, 2, 3, 4]
    with xr.open_dataset(tmp_path / SCENE / "ensemble.nc") as ds:
        assert list(ds["status"].values) == ["failed"] * 4


BAD_TARGETS = [
    ({"relative_se": 0.0}, "scenes.case1.target.relative_se"),
    ({"relative_se": 1.5}, "scenes.case1.target.relative_se"),
    ({"batch": 0}, "scenes.case1.target.batch"),
    ({"max_count": 2.5}, "scenes.case1.target.max_count"),
    ({"max_count": 1}, "scenes.case1.target.max_count"),  # below the first batch (seeds.count 2)
    ({"points": ["Q"]}, "scenes.case1.target.points"),
    ({"components": ["xz"]}, "scenes.case1.target.components"),
    ({"every": 3}, "scenes.case1.target"),
    ({"relative_se": None}, "scenes.case1.target"),  # None: the key removed (it is required)
]


@pytest.mark.parametrize(
    "change,named", BAD_TARGETS, ids=[f"{next(iter(c))}={next(iter(c.values()))}" for c, _ in BAD_TARGETS]
)
def test_a_bad_target_is_refused_naming_the_key(tmp_path, change, named):
    config = adaptive_config(relative_se=0.1, max_count=8)
    target = config["scenes"]["case1"]["target"]
    for key, value in change.items():
        if value is None:
            del target[key]
        else:
            target[key] = value
    result = snakemake(tmp_path, "-n", configfile=write_config(tmp_path / "bad.yaml", config), check=False)
    message = result.stdout + result.stderr
    assert result.returncode != 0
    assert f"{named}:" in message or f"{named}." in message, message[-3000:]
    assert not (tmp_path / "results").exists()
