"""bench/rest_chain.py writes every rest-threshold arm of a deposition from one trajectory. Its
claim is that an arm written that way is the deposit a direct deposition at that threshold makes;
the oracle is yade/scene.py --deposit on the arm's own scene.json, read back by YADE itself."""

import json
import math
import subprocess

import pytest

from scene_util import REPO, YADE, have_yade, small_simulation

pytestmark = [pytest.mark.slow, pytest.mark.skipif(not have_yade(), reason="needs YADE")]

BENCH = ["env", f"PYTHONPATH={REPO / 'yade'}:{REPO / 'bench'}", "unshare", "--net", "--map-root-user"]
BENCH += ["yade", "-n", "-x", "-j1", str(REPO / "bench" / "rest_chain.py")]
# the small Case 2 scene (300 disks, 20 D wide), its footing stopped at the first reach
TINY = small_simulation(
    "small_case2",
    {
        "equilibrium": {"unbalanced_force": 0.1},  # a 300-grain frictionless column creeps above 0.01 for long
        "loading": {"approach": "until_force"},
    },
)


def state(deposit, out):
    run = subprocess.run(
        YADE + [str(REPO / "tests" / "yade_deposit_state.py"), str(deposit), str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    return json.loads(out.read_text())


def test_each_arm_of_the_chain_is_the_direct_deposition(tmp_path):
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps({"base": TINY, "thresholds": [1e-4, 1e-5]}))
    out = tmp_path / "chain"
    run = subprocess.run(BENCH + [str(plan), "1", str(out)], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    loose = state(out / "ke1e-04" / "deposits" / "1.yade.gz", tmp_path / "loose.json")
    chained = state(out / "ke1e-05" / "deposits" / "1.yade.gz", tmp_path / "chained.json")
    direct_file = tmp_path / "direct.yade.gz"
    direct_run = subprocess.run(
        YADE
        + [str(REPO / "yade" / "scene.py"), "--deposit", str(out / "ke1e-05" / "scene.json"), "1", str(direct_file)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert direct_run.returncode == 0, (direct_run.stdout + direct_run.stderr)[-3000:]
    direct = state(direct_file, tmp_path / "direct.json")
    # the strict arm continued the loose one's trajectory: it stopped later, and exactly where a
    # direct deposition at its threshold stops, with the same bodies, records and pre-load record
    assert chained["iter"] > loose["iter"] > 0
    assert chained["iter"] == direct["iter"] and chained["time"] == direct["time"]
    assert chained["bodies"] == direct["bodies"]
    assert chained["records"] == direct["records"]
    assert chained["preload_arrays"] == direct["preload_arrays"]
    assert chained["deposition_hash"] == direct["deposition_hash"] != loose["deposition_hash"]
    # a chain continued from the loose arm's saved deposit to the strict threshold (the study's 1e-7
    # arm continues saved 1e-6 deposits): a continuation of a saved file is not bit-identical to the
    # uninterrupted run (yade/PROTOCOL.md, Stages), so it is the same packing a little further on,
    # stopped at the strict test, with cumulative records
    resumed_plan = tmp_path / "resumed.json"
    start = {"threshold": 1e-4, "deposits": str(out / "ke1e-04" / "deposits")}
    resumed_plan.write_text(json.dumps({"base": TINY, "thresholds": [1e-5], "from": start}))
    run = subprocess.run(
        BENCH + [str(resumed_plan), "1", str(tmp_path / "resumed")], capture_output=True, text=True, timeout=600
    )
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    resumed = state(tmp_path / "resumed" / "ke1e-05" / "deposits" / "1.yade.gz", tmp_path / "resumed.json")
    assert resumed["iter"] > loose["iter"]
    assert resumed["deposition_hash"] == chained["deposition_hash"]
    (rec,) = [r for r in resumed["records"] if r["name"] == "deposition"]
    (loose_rec,) = [r for r in loose["records"] if r["name"] == "deposition"]
    # the loose arm stopped where the strict test still failed (the chained arm went on), so its
    # KE/(W·D) was >= 1e-5 there; the resumed one stopped below it (one scale W·D for both)
    assert rec["iterations"] == resumed["iter"] and rec["kinetic_energy"] < loose_rec["kinetic_energy"]
    d = 0.01  # the schema's mean diameter
    moved = sorted(math.dist(p[:3], q[:3]) for p, q in zip(resumed["bodies"], chained["bodies"], strict=True))
    # the chained arm's packing, not another one (a few surface grains creep further)
    assert moved[len(moved) // 2] < 0.05 * d, moved[:: len(moved) // 10]
