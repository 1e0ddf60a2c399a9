"""The stability matrix on its cheapest cases, for real (YADE + Snakemake in a scratch dir): a tiny
packing at two stiffnesses finishes and passes every check with dt ∝ E^-1/2; the matrix's own
equal-disk case (300 disks, ΔD/D = 0) finishes and passes; a time step 50× the stable one and a
simulated-time cap far below the settle time stop as failed runs with the specific cause they
expect; the same guard on a case that expects a pass is flagged as not as expected;
results/stability/tables/stability.csv says so."""

import copy
import csv
import json
import re

import numpy as np
import pytest

from granular.config_files import load
from granular.io.runfile import read_run
from workflow_util import REPO, snakemake, write_config

CASES = ("tiny_n30", "monodisperse", "unstable_dt", "capped")


@pytest.fixture(scope="module")
def stability_run(tmp_path_factory):
    """(work directory, {case: row of stability.csv})."""
    workdir = tmp_path_factory.mktemp("stability")
    config = load(REPO / "config" / "stability.yaml")  # every scene expanded from the small scenes
    scenes = {name: config["scenes"][name] for name in CASES}
    soft = copy.deepcopy(scenes["tiny_n30"])
    soft["simulation"]["young_modulus"] = 1.0e8
    scenes["tiny_soft"] = soft
    for name in ("unstable_dt", "capped"):  # same tiny packing: seconds, not tens of seconds
        sim = scenes[name]["simulation"]
        sim.update(n_particles=30, box_width=0.06)
        scenes[name]["measurement"] = scenes["tiny_n30"]["measurement"]
    unexpected = copy.deepcopy(scenes["unstable_dt"])  # a guard on a case that must pass
    del unexpected["expect"]
    scenes["guard_on_valid"] = unexpected
    config["scenes"] = scenes
    config["analysis"] = {"application": {"scene": "tiny_n30"}}
    configfile = write_config(workdir / "stability.yaml", config)
    snakemake(workdir, "--cores", "1", "stability", configfile=configfile)
    with open(workdir / "results" / "stability" / "tables" / "stability.csv") as f:
        return workdir, {row["case"]: row for row in csv.DictReader(f)}


@pytest.fixture(scope="module")
def stability_table(stability_run):
    return stability_run[1]


def closed_form_dt(scene, r):
    """dt = safety · √(m_min / k_max), m_min = ρ π r_min² (a disk of unit thickness), k_max = E r_max
    · max(1, k_s/k_n) (grain-grain k_n = 2E R₁R₂/(R₁+R₂) and wall k_n = E R are at most E r_max), × dt_factor."""
    m_min = scene["density"] * np.pi * r.min() ** 2
    k_max = scene["young_modulus"] * r.max() * max(1.0, scene["stiffness_ratio"])
    return scene["time_step"]["safety_factor"] * np.sqrt(m_min / k_max) * scene["testing"]["dt_factor"]


def test_finished_cases_pass_every_check(stability_run):
    workdir, stability_table = stability_run
    for name in ("tiny_n30", "tiny_soft"):
        row = stability_table[name]
        assert row["outcome"] == "ok" and row["verdict"] == "pass", row
        assert row["checks_passed"] == "True" and row["failed_checks"] == ""
        assert float(row["force_balance_error"]) < 0.01
        assert float(row["max_overlap_ratio"]) < float(row["overlap_limit"])
        assert float(row["ke_ratio"]) < float(row["ke_limit"])
        assert float(row["dt"]) == pytest.approx(float(row["dt_expected"]), rel=1e-9)
        scene = json.loads((workdir / "results" / "stability" / name / "scene.json").read_text())
        assert scene["time_step"]["mode"] == "safety"
        run = read_run(workdir / "results" / "stability" / name / "runs" / "1.npz")
        assert float(row["dt"]) == pytest.approx(closed_form_dt(scene, run.r), rel=1e-5)  # %.6g in the table
        assert int(float(row["steps"])) > 0 and float(row["wall_s"]) > 0
        assert int(row["N"]) == 30


def test_equal_disks_finish_and_pass(stability_table):
    # the drop-and-roll start once stacked equal disks on each other → NaN guard, once called
    # a "clear failure"; the matrix's own case (300 disks, ΔD/D = 0), unchanged
    row = stability_table["monodisperse"]
    assert float(row["spread"]) == 0.0 and int(row["N"]) == 300
    assert row["outcome"] == "ok" and row["verdict"] == "pass", row
    assert row["expected"] == "pass" and row["as_expected"] == "True"


def test_every_case_gets_its_expected_verdict_and_a_mismatch_is_flagged(stability_table):
    for name, row in stability_table.items():
        if name != "guard_on_valid":
            assert row["as_expected"] == "True", row
    row = stability_table["guard_on_valid"]
    assert row["outcome"] == "failed" and row["expected"] == "pass" and row["as_expected"] == "False"
    assert row["verdict"] == "NOT AS EXPECTED: clear failure (guard)", row


def test_time_step_follows_the_stiffness(stability_table):
    stiff, soft = stability_table["tiny_n30"], stability_table["tiny_soft"]
    # same packing (same seed and radii), E 100× apart: dt ∝ E^-1/2 gives 10×
    assert float(soft["dt"]) / float(stiff["dt"]) == pytest.approx(10.0, rel=1e-5)
    assert float(soft["dt_sqrtE"]) == pytest.approx(float(stiff["dt_sqrtE"]), rel=1e-9)


def test_unstable_time_step_is_a_clear_guard_failure(stability_table):
    row = stability_table["unstable_dt"]
    assert row["outcome"] == "failed" and row["verdict"] == "clear failure (guard)", row
    assert row["expected"] == "clear failure (guard)" and row["as_expected"] == "True"
    assert "stage deposition" in row["cause"]
    assert row["dt"] == "" and row["checks_passed"] == ""
    # stopped at once, no hang: the job's CPU time, which a loaded machine does not inflate (a hang
    # that waits is bounded by the fixture's timeout)
    assert float(row["cpu_s"]) < 30


def test_time_cap_is_a_clear_not_converged_failure(stability_table):
    row = stability_table["capped"]
    assert row["outcome"] == "failed" and row["verdict"] == "clear failure (not converged)", row
    assert row["expected"] == "clear failure (not converged)" and row["as_expected"] == "True"
    found = re.search(r"not converged: .* after ([\d.]+) s simulated .*cap max_time", row["cause"])
    assert found and float(found.group(1)) == pytest.approx(0.07, rel=0.01), row["cause"]
