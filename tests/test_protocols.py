"""The Case 2 protocol study through the real workflow on tiny scenes: scenes that share a
deposition run one deposit job per seed, their run files carry bit-identical pre-load packings (so
the comparison between protocols is paired), a failed deposition is recorded as a failed run in
every scene that shares it, and rule protocol_study writes its table, speed steps and figure."""

import copy
import json

import numpy as np
import pytest

from granular.io.runfile import read_run
from scene_util import REPO
from workflow_util import dry_run_jobs, smoke_config, snakemake, write_config

STUDY = "protocols_test"
SEEDS = [1, 2, 3]


def protocol_config():
    config = smoke_config()
    config["study"] = STUDY
    case2 = config["scenes"]["case2"]
    case2["seeds"] = {"first": 1, "count": len(SEEDS)}
    case2["simulation"]["loading"].update(surface_load=8000.0, approach="until_force")
    scenes = {}
    for name, loading in (
        ("uf1", {"push_speed": 0.01}),
        ("uf5", {"push_speed": 0.05}),
        ("uf5_rest", {"push_speed": 0.05, "after_first_reach": "rest"}),
    ):
        scene = copy.deepcopy(case2)
        scene["simulation"]["loading"].update(loading)
        scenes[name] = scene
    config["scenes"] = scenes
    config["studies"] = {"protocols": {"scenes": list(scenes)}}
    config["analysis"] = {"application": {"scene": "uf5"}}
    return config


TARGETS = [f"results/{STUDY}/tables/protocols.csv", f"results/{STUDY}/figures/protocols.png"]


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    work = tmp_path_factory.mktemp("protocols")
    configfile = write_config(work / "protocols.yaml", protocol_config())
    planned = dry_run_jobs(snakemake(work, *TARGETS, "-n", configfile=configfile).stdout)
    # what a deposit killed mid-write (O.save) leaves: its temporary, named after the target
    deposition = next(j["wildcards"]["deposition"] for j in planned if j["rule"] == "deposit")
    folder = work / "results" / STUDY / "deposits" / deposition
    folder.mkdir(parents=True)
    (folder / ".1.yade.gz.tmp-99999.yade.gz").write_bytes(b"half a packing")
    result = snakemake(work, *TARGETS, configfile=configfile)
    return work, configfile, planned, result


def test_one_deposit_per_seed_shared_by_every_protocol(study):
    work, _, planned, _ = study
    deposits = [j for j in planned if j["rule"] == "deposit"]
    assert sorted(int(j["wildcards"]["seed"]) for j in deposits) == SEEDS
    assert len({j["wildcards"]["deposition"] for j in deposits}) == 1
    assert len([j for j in planned if j["rule"] == "simulate"]) == 3 * len(SEEDS)
    folder = next((work / "results" / STUDY / "deposits").iterdir())
    # kept, and the stale temporary of a killed deposit is gone
    assert sorted(p.name for p in folder.iterdir() if p.name.endswith(".yade.gz")) == [f"{s}.yade.gz" for s in SEEDS]
    assert [json.loads((folder / f"{s}.json").read_text())["status"] for s in SEEDS] == ["ok"] * len(SEEDS)


def test_protocols_share_the_preload_packing_bit_for_bit(study):
    work = study[0]
    for seed in SEEDS:
        runs = {s: read_run(work / "results" / STUDY / s / "runs" / f"{seed}.npz") for s in ("uf1", "uf5", "uf5_rest")}
        ref = runs["uf1"]
        for name, run in runs.items():
            for key in ("x", "h", "stress", "n_contacts"):
                assert np.array_equal(getattr(run.preload, key), getattr(ref.preload, key)), (name, seed, key)
            assert run.meta["deposit"]["deposition_hash"] == ref.meta["deposit"]["deposition_hash"]
        # and the protocols did differ after it
        assert not np.array_equal(runs["uf1"].stress, runs["uf5"].stress)
        assert runs["uf5_rest"].meta["footing"]["first_reach"] == runs["uf5"].meta["footing"]["first_reach"]


def test_protocol_table_rows(study):
    import csv

    work = study[0]
    with open(work / "results" / STUDY / "tables" / "protocols.csv") as f:
        rows = {r["scene"]: r for r in csv.DictReader(f)}
    assert set(rows) == {"uf1", "uf5", "uf5_rest"}
    for name in ("uf1", "uf5"):
        assert float(rows[name]["load_over_target"]) >= 1.0  # stopped at the first reach
        assert float(rows[name]["kinetic_energy"]) > 0
    assert float(rows["uf5_rest"]["load_over_target"]) < float(rows["uf5"]["load_over_target"])
    assert float(rows["uf1"]["push_speed"]) == 0.01 and rows["uf5_rest"]["after_first_reach"] == "rest"
    with open(work / "results" / STUDY / "tables" / "protocol_steps.csv") as f:
        steps = list(csv.DictReader(f))
    assert [(s["from"], s["to"]) for s in steps] == [("uf1", "uf5")]
    assert int(steps[0]["n_paired"]) == len(SEEDS)


BENCH_YADE = ["env", f"PYTHONPATH={REPO / 'yade'}:{REPO / 'bench'}", "unshare", "--net", "--map-root-user"]
BENCH_YADE += ["yade", "-n", "-x", "-j1", str(REPO / "bench" / "footing_protocols.py")]


def bench_plan(path, base, variant_loading):
    base = {k: v for k, v in base.items() if k != "name"}
    plan = {
        "base": base,
        "depositions": {"rest": {}},
        "variants": {"v": {"deposition": "rest", "loading": variant_loading}},
    }
    path.write_text(json.dumps(plan))
    return path


def test_the_bench_continues_a_workflow_deposit_bit_for_bit(study, tmp_path):
    """bench/footing_protocols.py on the workflow's deposits (its scene.json and deposits folder):
    a variant with a scene's own loading writes that scene's run file bit for bit (the deposit is
    loaded, not redone); a plan whose deposition differs from the scene's (a grain key, or a loading
    key that the early switch gives the deposition) is refused, naming the key."""
    import subprocess

    work = study[0]
    scene_json = work / "results" / STUDY / "uf5" / "scene.json"
    deposits = next((work / "results" / STUDY / "deposits").iterdir())
    base = json.loads(scene_json.read_text())
    plan = bench_plan(tmp_path / "plan.json", base, {})
    out = tmp_path / "out"
    run = subprocess.run(
        BENCH_YADE + [str(plan), "1", str(out), str(scene_json), str(deposits)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    assert "deposition loaded from" in run.stdout
    mine, theirs = read_run(out / "v" / "1.npz"), read_run(work / "results" / STUDY / "uf5" / "runs" / "1.npz")
    for key in ("x", "h", "stress", "n_contacts", "velocity"):
        assert np.array_equal(getattr(mine, key), getattr(theirs, key)), key
        assert np.array_equal(getattr(mine.preload, key), getattr(theirs.preload, key)), key
    early_loading = dict(base["loading"], switch_ke_ratio=1e-4)  # a loading key the deposition uses
    for name, changed, expected in (
        ("spread", dict(base, diameter_spread=0.07), "diameter_spread: plan 0.07, scene 0.05"),
        ("early", dict(base, loading=early_loading), "loading: plan {'switch_ke_ratio': 0.0001"),
    ):
        other = bench_plan(tmp_path / f"{name}.json", changed, {})
        refused = subprocess.run(
            BENCH_YADE + [str(other), "1", str(tmp_path / name), str(scene_json), str(deposits)],
            capture_output=True,
            text=True,
            timeout=600,
        )
        message = refused.stdout + refused.stderr
        assert refused.returncode != 0, message[-3000:]
        assert f"not the plan's deposition: {expected}" in message, message[-3000:]
        assert not (tmp_path / name / "v").exists()
    # a plan whose second deposition is not the workflow's names the one that is: that one is
    # loaded, the other is deposited here (the floor study's rough arm beside the default's deposits)
    mixed = json.loads(bench_plan(tmp_path / "mixed.json", base, {}).read_text())
    mixed["depositions"]["wide"] = {"diameter_spread": 0.07}
    mixed["variants"]["w"] = {"deposition": "wide"}
    mixed["workflow_deposits"] = ["rest"]
    (tmp_path / "mixed.json").write_text(json.dumps(mixed))
    both = subprocess.run(
        BENCH_YADE + [str(tmp_path / "mixed.json"), "1", str(tmp_path / "mixed"), str(scene_json), str(deposits)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert both.returncode == 0, (both.stdout + both.stderr)[-3000:]
    assert both.stdout.count("deposition loaded from") == 1
    assert np.array_equal(read_run(tmp_path / "mixed" / "v" / "1.npz").stress, theirs.stress)
    wide = read_run(tmp_path / "mixed" / "w" / "1.npz")
    assert wide.meta["deposition"] == "wide" and not np.array_equal(wide.preload.x, theirs.preload.x)
    mixed["workflow_deposits"] = ["rest", "nowhere"]
    (tmp_path / "mixed.json").write_text(json.dumps(mixed))
    named = subprocess.run(
        BENCH_YADE + [str(tmp_path / "mixed.json"), "1", str(tmp_path / "named"), str(scene_json), str(deposits)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert (
        named.returncode != 0
        and "workflow_deposits names no deposition of the plan: nowhere" in named.stderr + named.stdout
    )


def test_scenes_of_different_depositions_are_refused(tmp_path):
    config = protocol_config()
    config["scenes"]["uf5"]["simulation"]["deposition"]["damping"] = 0.1
    configfile = write_config(tmp_path / "bad.yaml", config)
    result = snakemake(tmp_path, *TARGETS, "-n", configfile=configfile, check=False)
    assert result.returncode != 0
    assert "studies.protocols.scenes: 'uf5' and 'uf1' do not share a deposition" in result.stderr + result.stdout


def test_a_failed_deposition_fails_the_run_in_every_scene_that_shares_it(tmp_path):
    """A time step 50× the stable one trips a guard in the deposition (exit 3, as the stability
    matrix's unstable_dt): no footing stage runs, every scene records the run as failed with the
    deposition's cause."""
    config = protocol_config()
    config["yade"]["keep_deposits"] = False  # temporary: the placeholder goes once both scenes ran
    config["studies"] = {"protocols": {"scenes": ["uf1", "uf5"]}}
    del config["scenes"]["uf5_rest"]
    for scene in config["scenes"].values():
        scene["seeds"] = {"first": 1, "count": 1}
        scene["simulation"]["testing"] = {"dt_factor": 50.0}
    configfile = write_config(tmp_path / "unstable.yaml", config)
    runs = [f"results/{STUDY}/{s}/runs/1.npz" for s in ("uf1", "uf5")]
    snakemake(tmp_path, *runs, configfile=configfile)
    for path in runs:
        run = read_run(tmp_path / path)
        assert run.meta["status"] == "failed" and run.meta["exit_code"] == 3
        assert run.meta["cause"].startswith("deposition failed: ")
    assert not list((tmp_path / "results" / STUDY / "deposits").glob("*/*.yade.gz"))


def test_a_footing_key_reruns_that_scenes_footing_only(study):
    """A changed push speed is no change of the deposition: the changed scene's footing stages run
    again on the kept deposits, the other protocols' runs stay."""
    work, _, _, _ = study
    config = protocol_config()
    config["scenes"]["uf5"]["simulation"]["loading"]["push_speed"] = 0.03
    configfile = write_config(work / "changed.yaml", config)
    jobs = dry_run_jobs(snakemake(work, *TARGETS, "-n", configfile=configfile).stdout)
    simulated = sorted((j["wildcards"]["scene"], int(j["wildcards"]["seed"])) for j in jobs if j["rule"] == "simulate")
    assert simulated == [("uf5", s) for s in SEEDS]
    assert not [j for j in jobs if j["rule"] == "deposit"]
