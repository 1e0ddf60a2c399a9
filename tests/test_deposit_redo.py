"""A corrupt deposit of a shared deposition (one of the faults a cluster run meets): the workflow
finds it when it starts and says so in its log; when a scene added later needs it, the workflow
redoes that seed's deposition and the footing runs on it in every scene that shares it, and nothing
else; the redone run files are bit-identical to the first ones. The scene's own refusal of a corrupt
or foreign deposit: tests/test_deposit_checks.py."""

import copy
import os

import pytest

from fault_util import same_run
from workflow_util import dry_run_jobs, file_states, smoke_config, snakemake, write_config

pytestmark = pytest.mark.slow  # real YADE scenes through Snakemake (tests/README.md)

STUDY = "deposit_redo"
SCENES = ("push", "until_force")
ADDED = "push_fast"  # a protocol added after the first run, on the same deposition
SEEDS = (1, 2)


def targets(scenes):
    return [f"results/{STUDY}/{scene}/runs/{seed}.npz" for scene in scenes for seed in SEEDS]


def shared_deposition_config(scenes):
    """smoke's case2 as scenes that share one deposition (only the footing's loading keys differ)."""
    config = smoke_config()
    config["study"] = STUDY
    case2 = config["scenes"]["case2"]
    case2["seeds"] = {"first": 1, "count": len(SEEDS)}
    loading = {"push": {}, "until_force": {"approach": "until_force", "push_speed": 0.1}, ADDED: {"push_speed": 0.1}}
    config["scenes"] = {name: copy.deepcopy(case2) for name in scenes}
    for name in scenes:
        config["scenes"][name]["simulation"]["loading"].update(loading[name])
    config["analysis"] = {"application": {"scene": "push"}}
    return config


def test_a_truncated_deposit_is_redone_with_its_footing_runs_and_nothing_else(tmp_path):
    work = tmp_path / "work"
    snakemake(
        work, *targets(SCENES), configfile=write_config(tmp_path / "first.yaml", shared_deposition_config(SCENES))
    )
    results = work / "results" / STUDY
    (deposits,) = (results / "deposits").iterdir()
    before = {scene: file_states(results / scene / "runs") for scene in SCENES}
    for scene in SCENES:
        for seed in SEEDS:
            (tmp_path / f"{scene}-{seed}.npz").write_bytes((results / scene / "runs" / f"{seed}.npz").read_bytes())
    kept_deposit = file_states(deposits)["1.yade.gz"]
    victim = deposits / "2.yade.gz"
    stat = victim.stat()
    victim.write_bytes(victim.read_bytes()[: stat.st_size // 2])
    os.utime(victim, ns=(stat.st_atime_ns, stat.st_mtime_ns))  # its time as it was: only the check can tell

    scenes = SCENES + (ADDED,)
    configfile = write_config(tmp_path / "added.yaml", shared_deposition_config(scenes))
    planned = snakemake(work, *targets(scenes), "-n", configfile=configfile)
    assert f"deposit results/{STUDY}/deposits/{deposits.name}/2.yade.gz: not a readable deposit: truncated" in (
        planned.stderr + planned.stdout
    )
    assert victim.exists()  # a dry run removes nothing

    rerun = snakemake(work, *targets(scenes), configfile=configfile)
    log = rerun.stdout + rerun.stderr
    assert (
        f"deposit results/{STUDY}/deposits/{deposits.name}/2.yade.gz: not a readable deposit: truncated" in log
        and "removed with its status: its deposition (seed 2) is redone with the footing runs on it" in log
    ), log[-3000:]
    jobs = [j for j in dry_run_jobs(log) if j["rule"] in ("deposit", "simulate")]
    # the redone deposit and its footing runs, and the added scene's runs: nothing else
    assert sorted((j["rule"], j["wildcards"].get("scene"), j["wildcards"]["seed"]) for j in jobs) == sorted(
        [
            ("deposit", None, "2"),
            ("simulate", ADDED, "1"),
            ("simulate", ADDED, "2"),
            ("simulate", "push", "2"),
            ("simulate", "until_force", "2"),
        ]
    )
    assert file_states(deposits)["1.yade.gz"] == kept_deposit
    for scene in SCENES:
        after = file_states(results / scene / "runs")
        assert after["1.npz"] == before[scene]["1.npz"]  # seed 1: untouched
        assert after["2.npz"][1] > before[scene]["2.npz"][1]  # seed 2: redone
        assert sorted(after) == ["1.npz", "2.npz"]
        for seed in SEEDS:
            assert same_run(results / scene / "runs" / f"{seed}.npz", tmp_path / f"{scene}-{seed}.npz"), (scene, seed)
