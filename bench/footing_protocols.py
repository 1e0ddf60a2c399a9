"""Case 2 footing protocols side by side on the same packings (the footing-settlement study, the Case 2 speed levers).

    bench/yade bench/footing_protocols.py <plan.json> <seed> <out dir> [<scene.json> <deposits dir>]

(bench/yade: YADE with yade/ and bench/ on the script's path.)

plan.json: {"base": <scene config (simulation block)>,
            "depositions": {name: <overrides of base>, ...},
            "variants": {name: {"deposition": name, "loading": {<overrides of base.loading>},
                                "stiffness_ratio": <k_s/k_n from the friction switch on>}, ...}}

Each deposition runs once per seed; every variant that names it continues from a copy of that
deposited packing (O.saveTmp/O.loadTmp), so variants are compared on identical packings (paired
differences). Writes <out dir>/<variant>/<seed>.npz in the run-file format (yade/FORMAT.md, meta
gains "protocol": variant name and "deposition_cpu_s"). Timing of each file: the footing stage is
the variant's own, the deposition's is the shared one.

With <scene.json> <deposits dir> (a workflow scene's config, e.g. results/default/case2/scene.json,
and the deposits it made, results/default/deposits/<id>/), a seed whose deposit <seed>.yade.gz is
there continues from it instead of depositing anew (yade/deposit.py checks that the deposit was
made for that scene and seed). The plan's deposition must then be the scene's: the two loaded configs'
deposition identities (scene_config.deposition_identity: every key but the name and the footing's
own loading keys; the progress interval left out too) are compared, and a difference is refused,
naming the key. A plan with several depositions, of which only one is the workflow's, names it:
"workflow_deposits": [name, ...] (default: every deposition); the others deposit here (the floor
study's rough arm beside the default run's flat deposits, docs/measurements/floor.md).
"""

import copy
import json
import os
import sys
import time

import deposit
import footing
import record
import scene_config
import stages
from plan import merged

from yade import O


def checked(raw, name):
    path = f"/tmp/footing_protocols_{os.getpid()}_{name}.json"
    with open(path, "w") as handle:
        json.dump(dict(raw, name=name), handle)
    cfg, raw = scene_config.load(path)
    os.unlink(path)
    return cfg, raw


def set_stiffness_ratio(ratio):
    """k_s/k_n on the materials (new contacts) and every existing contact."""
    for mat in O.materials:
        mat.poisson = ratio
    for inter in O.interactions:
        if inter.isReal:
            inter.phys.ks = inter.phys.kn * ratio


def same_deposition(plan_cfg, scene_cfg):
    """Refuse a workflow deposit whose scene deposits differently from the plan's deposition: the
    two loaded configs' deposition identities (scene_config.deposition_identity, defaults filled)
    must agree but for the progress interval, which only sets how often a run prints."""
    mine, theirs = (
        {k: v for k, v in scene_config.deposition_identity(c).items() if k != "progress_interval_s"}
        for c in (plan_cfg, scene_cfg)
    )
    differ = sorted(k for k in set(mine) | set(theirs) if mine.get(k) != theirs.get(k))
    if differ:
        raise SystemExit(
            "[protocols] the workflow's deposits are not the plan's deposition: "
            + "; ".join(f"{k}: plan {mine.get(k)!r}, scene {theirs.get(k)!r}" for k in differ)
        )


def deposited(cfg, seed, source):
    """(scene, deposition CPU-s): a workflow deposit if `source` = (scene cfg, raw, file) names one
    that exists, else a deposition run here."""
    if source is not None and os.path.exists(source[2]):
        scene_cfg, scene_raw, path = source
        same_deposition(cfg, scene_cfg)
        scene, preload = deposit.load(path, scene_cfg, scene_raw, seed)
        scene.cfg = cfg
        print(f"[protocols] seed {seed}: deposition loaded from {path}", flush=True)
        return scene, preload, time.process_time() - scene.cpu0
    scene = stages.RunState(cfg, seed)
    stages.build(scene)
    if stages.deposition(scene):  # loading.switch_ke_ratio: friction on, settle
        stages.friction_switch(scene)
        stages.settle(scene)
    return scene, record.preload(scene), time.process_time() - scene.cpu0


def main(plan_path, seed, out_dir, scene_path=None, deposits=None):
    with open(plan_path) as handle:
        plan = json.load(handle)
    unknown = sorted(set(plan.get("workflow_deposits", [])) - set(plan["depositions"]))
    if unknown:
        raise SystemExit(f"[protocols] workflow_deposits names no deposition of the plan: {', '.join(unknown)}")
    for dep_name, dep_over in plan["depositions"].items():
        users = {
            v: spec
            for v, spec in plan["variants"].items()
            if spec["deposition"] == dep_name and seed <= spec.get("max_seed", seed)
        }
        todo = {v: s for v, s in users.items() if not os.path.exists(os.path.join(out_dir, v, f"{seed}.npz"))}
        if not todo:
            continue
        O.reset()
        cfg, raw = checked(merged(plan["base"], dep_over), dep_name)
        source = None
        if scene_path is not None and dep_name in plan.get("workflow_deposits", plan["depositions"]):
            scene_cfg, scene_raw = scene_config.load(scene_path)
            source = (scene_cfg, scene_raw, os.path.join(deposits, f"{seed}.yade.gz"))
        scene, preload, dep_cpu = deposited(cfg, seed, source)
        saved = {k: copy.deepcopy(getattr(scene, k)) for k in ("records", "timing", "energy_input")}
        O.saveTmp("deposited")
        for variant, spec in todo.items():
            O.loadTmp("deposited")
            v_raw = merged(merged(plan["base"], dep_over), {"loading": spec.get("loading", {})})
            if "stiffness_ratio" in spec:
                v_raw["stiffness_ratio"] = spec["stiffness_ratio"]
            scene.cfg, raw_v = checked(v_raw, variant)
            for key, value in saved.items():
                setattr(scene, key, copy.deepcopy(value))
            scene.footing = None
            scene.boundary_ids.pop("footing", None)
            scene.wall0, scene.cpu0 = time.perf_counter(), time.process_time() - dep_cpu
            stages.friction_switch(scene)
            if "stiffness_ratio" in spec:
                set_stiffness_ratio(spec["stiffness_ratio"])
            try:
                footing.footing_stage(scene)
            except Exception as err:  # a guard or not-converged stop: record, go on
                print(f"[protocols] {variant} seed {seed}: {err}", flush=True)
                continue
            os.makedirs(os.path.join(out_dir, variant), exist_ok=True)
            record.write(
                scene,
                raw_v,
                os.path.join(out_dir, variant, f"{seed}.npz"),
                preload,
                extra={"protocol": variant, "deposition": dep_name, "deposition_cpu_s": dep_cpu},
            )


main(sys.argv[1], int(sys.argv[2]), sys.argv[3], *sys.argv[4:6])
sys.exit(0)
