"""Case 2 depositions to rest at several kinetic-energy thresholds, from one trajectory.

    bench/yade bench/rest_chain.py <plan.json> <seed> <out dir>

plan.json: {"base": <scene config (simulation block)>,
            "thresholds": [1e-5, 1e-6, 1e-7],          # equilibrium.kinetic_energy, loosest first
            "cap_steps": {"1e-07": 150000},             # optional: extra steps allowed past the previous arm
            "from": {"threshold": 1e-6, "deposits": "<dir>"}}  # optional: continue saved deposits

With "from", the chain does not deposit from the start: it loads <dir>/<seed>.yade.gz, the deposit
an earlier chain (or the workflow) wrote at that threshold for the same base, and continues it to
the plan's thresholds (all stricter). A saved deposit is YADE's whole state, but a continuation of a
saved file is not bit-identical to the run uninterrupted (yade/PROTOCOL.md, Stages): it is the same
packing a little further on (tests/test_rest_chain.py: within 5 % of D of the chained arm), a
sample of the strict arm's deposition, not its bit-for-bit copy. Its records and CPU-s are
cumulative from the original start, as for any arm.

A deposition to rest ends at the first check at which the unbalanced force and KE/(W·D) are both
below their thresholds. Nothing but that test differs between thresholds, and the checks only read
the state, so the deposition at 1e-6 passes through the state at which the one at 1e-5 stopped,
step for step: one trajectory gives every arm for the cost of the strictest one. At each arm's
stop this writes <out dir>/<arm>/deposits/<seed>.yade.gz (yade/deposit.py, with the arm's own
deposition identity, so bench/footing_protocols.py and the workflow accept it) and that arm's
<out dir>/<arm>/scene.json (once). The arm's records and timing are cumulative from the start
(its deposition's iterations, simulated time and CPU-s), as a direct deposition would record them;
tests/test_rest_chain.py checks that an arm written this way is the direct deposition's deposit.
An arm not reached within its cap is reported and the chain stops there.
"""

import copy
import json
import os
import sys
import time

import deposit
import guards
import record
import scene_config
import stages
from plan import merged

from yade import O


def arm_name(threshold):
    return f"ke{threshold:.0e}"


def arm_config(base, threshold, out_dir):
    raw = merged(base, {"equilibrium": {"kinetic_energy": threshold}})
    raw["name"] = arm_name(threshold)
    path = os.path.join(out_dir, raw["name"], "scene.json")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    if not os.path.exists(path):
        with open(path, "w") as handle:
            json.dump(raw, handle, indent=1)
    return scene_config.load(path)


def merge_records(first, later):
    """One "deposition" record and timing entry from the chain's consecutive legs."""
    out = dict(later)
    out["iterations"] = first["iterations"] + later["iterations"]
    out["sim_time"] = first["sim_time"] + later["sim_time"]
    return out


def main(plan_path, seed, out_dir):
    with open(plan_path) as handle:
        plan = json.load(handle)
    scene = None
    done_record = done_timing = None
    start = plan.get("from")
    if start is not None:
        if any(t >= start["threshold"] for t in plan["thresholds"]):
            raise ValueError(f"{plan_path}: every threshold must be stricter than the deposits' {start['threshold']}")
        cfg, raw = arm_config(plan["base"], start["threshold"], out_dir)
        scene, _ = deposit.load(os.path.join(start["deposits"], f"{seed}.yade.gz"), cfg, raw, seed)
        done_record, done_timing = scene.records.pop(), scene.timing["deposition"]
    for threshold in plan["thresholds"]:
        cfg, raw = arm_config(plan["base"], threshold, out_dir)
        path = os.path.join(out_dir, arm_name(threshold), "deposits", f"{seed}.yade.gz")
        if scene is None:
            scene = stages.RunState(cfg, seed)
            stages.build(scene)
        else:
            scene.cfg = cfg
            cap = plan.get("cap_steps", {}).get(arm_name(threshold))
            if cap is not None:  # a cap on this leg only (a run-time limit: cfg, not raw, so not the identity)
                scene.cfg = copy.deepcopy(cfg)
                scene.cfg["deposition"]["max_time"] = cap * O.dt
        switch_iter = scene.settle_switch_iter  # a later leg must not move the damping switch's record
        try:
            stages.deposition(scene)
        except guards.Stop as stop:
            print(f"[chain] seed {seed}: {arm_name(threshold)} not reached: {stop}", flush=True)
            return
        rec, timing = scene.records.pop(), scene.timing["deposition"]
        if done_record is not None:
            scene.settle_switch_iter = switch_iter
            rec = merge_records(done_record, rec)
            timing = {k: done_timing[k] + timing[k] for k in timing}
        scene.records.append(rec)
        scene.timing["deposition"] = timing
        done_record, done_timing = rec, timing
        scene.cfg = cfg
        os.makedirs(os.path.dirname(path), exist_ok=True)
        cpu = time.process_time()
        deposit.save(scene, raw, path, record.preload(scene))
        scene.cpu0 += time.process_time() - cpu  # the chain's own writing is not the arm's cost
        print(
            f"[chain] seed {seed}: {arm_name(threshold)} at rest after {rec['iterations']} steps, "
            f"{timing['cpu_s']:.1f} CPU-s; wrote {path}",
            flush=True,
        )
        scene.records.pop()  # the next leg appends its own


main(sys.argv[1], int(sys.argv[2]), sys.argv[3])
sys.exit(0)
