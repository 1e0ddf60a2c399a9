# The seeds of each scene: its seeds block, or for a scene with a `target:` (an adaptive ensemble)
# every batch the checkpoint decide_batch requested, found by walking its decisions from the first
# batch on; and the input functions that name one file per seed. A function that walks the
# decisions waits for the checkpoints, so it may only run inside an input function.
import json
import re


def first_batch(scene):
    """seeds.first … seeds.first + seeds.count − 1: the ensemble, or the first batch of a target."""
    seeds = scene_config(scene)["seeds"]
    return list(range(seeds["first"], seeds["first"] + seeds["count"]))


def first_seed(scene):
    return scene_config(scene)["seeds"]["first"]


def seed_count_bound(scene):
    """The most packings the ensemble can hold: seeds.count, or target.max_count."""
    target = scene_target(scene)
    return target["max_count"] if target else scene_config(scene)["seeds"]["count"]


def scene_target(scene):
    """The scene's target block with its defaults (batch: seeds.count, points: every control
    point), or None for a fixed ensemble."""
    target = scene_config(scene).get("target")
    if target is None:
        return None
    return {
        "relative_se": target["relative_se"],
        "max_count": target["max_count"],
        "batch": target.get("batch", scene_config(scene)["seeds"]["count"]),
        "points": target.get("points", list(scene_measurement(scene)["points"])),
        "components": target["components"],
    }


ADAPTIVE_SCENES = [scene for scene in SCENES if scene_config(scene).get("target") is not None]


def scene_seeds(scene):
    """The seeds of the scene's ensemble, in order: its seeds block, or for a scene with a target
    every batch the decisions requested (only inside an input function: it waits for the
    checkpoints)."""
    if scene_target(scene) is None:
        return first_batch(scene)
    return [seed for batch in target_batches(scene) for seed in batch]


def decision(scene, batch):
    """The decision after batch `batch` of the scene (the checkpoint's output). Until the checkpoint
    has run (or while it must run again) this raises Snakemake's IncompleteCheckpointException,
    which makes the calling input function wait for it."""
    with open(checkpoints.decide_batch.get(scene=scene, batch=batch).output[0]) as f:
        return json.load(f)


def target_batches(scene, upto=None):
    """[[seeds of batch 0], [batch 1], …]: batch 0 is the seeds block, each next one what the
    decision before it requested, up to the decision that stopped (or up to batch `upto`)."""
    batches = [first_batch(scene)]
    while upto is None or len(batches) <= upto:
        requested = decision(scene, len(batches) - 1)["next_batch"]
        if requested is None:
            if upto is not None:
                raise WorkflowError(
                    f"{decision_file(scene, upto)}: no such batch, the decision after batch "
                    f"{len(batches) - 1} stopped the ensemble"
                )
            break
        batches.append(list(range(requested["first"], requested["first"] + requested["count"])))
    return batches


def scene_decisions(scene):
    """Every decision file of the scene, batch 0 to the stop (for an input function)."""
    return [decision_file(scene, k) for k in range(len(target_batches(scene)))]


def per_run_files(path_of, scenes):
    """path_of(scene, seed) for every seed of every scene, scene by scene, seed by seed: the order
    granular.io.snakemake_job.per_run reads them back in."""
    return [path_of(scene, seed) for scene in scenes for seed in scene_seeds(scene)]


def scene_extracts(wildcards):
    return [extract_file(wildcards.scene, seed) for seed in scene_seeds(wildcards.scene)]


def scene_runs(wildcards):
    return [run_file(wildcards.scene, seed) for seed in scene_seeds(wildcards.scene)]


def batch_inputs(wildcards):
    """The extracts of batches 0…k (k = the batch wildcard) and the decision after batch k − 1."""
    k = int(wildcards.batch)
    batches = target_batches(wildcards.scene, upto=k)
    inputs = {"extracts": [extract_file(wildcards.scene, seed) for batch in batches for seed in batch]}
    if k > 0:
        inputs["previous"] = decision_file(wildcards.scene, k - 1)
    return inputs


def trail_inputs(wildcards):
    seeds = scene_seeds(wildcards.scene)
    return {
        "decisions": scene_decisions(wildcards.scene),
        "ensemble": ensemble_path(wildcards.scene),
        "benchmarks": [simulate_benchmark_file(wildcards.scene, seed) for seed in seeds],
    }


def planning_inputs(wildcards):
    """Every scene's ensemble.nc and the simulate benchmarks of its seeds (named by scene)."""
    inputs = {f"ensemble_{scene}": ensemble_path(scene) for scene in SCENES}
    for scene in SCENES:
        inputs[f"benchmarks_{scene}"] = [simulate_benchmark_file(scene, seed) for seed in scene_seeds(scene)]
    return inputs


def band_planning_inputs(wildcards):
    """Every grain scene's band_tests.json and the simulate benchmarks of its seeds (named by scene)."""
    inputs = {f"bands_{scene}": study_path(f"{scene}/band_tests.json") for scene in GRAIN_SCENES}
    for scene in GRAIN_SCENES:
        inputs[f"benchmarks_{scene}"] = [simulate_benchmark_file(scene, seed) for seed in scene_seeds(scene)]
    return inputs


def vtk_seeds(scene):
    """The scene's seeds that get VTK files (config vtk.seeds, among the seeds of its seeds block)."""
    chosen = config.get("vtk", {}).get("seeds", "first")
    if chosen == "none":
        return []
    if chosen == "first":
        return [first_seed(scene)]
    return [seed for seed in first_batch(scene) if seed in chosen]


def snapshot_seeds(scene):
    """The scene's seeds whose runs take snapshots (scenes.<scene>.snapshots.seeds, among the seeds of
    its seeds block), none unless a stage is asked for too."""
    block = scene_config(scene)["snapshots"]
    if not snapshot_stages(scene):
        return []
    return [seed for seed in first_batch(scene) if seed in block["seeds"]]


def snapshot_stages(scene):
    """{stage: spec} of the stages whose frames the scene's snapshot runs take (yade/snapshots.py)."""
    block = scene_config(scene)["snapshots"]
    return {stage: block[stage] for stage in ("deposition", "footing") if stage in block}


def snapshot_scene():
    """The scene wildcard of simulate_snapshots: a regex that matches a scene only where the path goes
    on to a file of one of its snapshot seeds (a lookahead: every file of the job, run, snapshots,
    log and benchmark, ends in /<seed>.<ext>), so the constraint is on the (scene, seed) pair."""
    pairs = []
    for scene in SCENES:
        seeds = snapshot_seeds(scene)
        if seeds:
            pairs.append(f"{re.escape(scene)}(?=/(?:.*/)?(?:{'|'.join(map(str, seeds))})\\.[a-z]+$)")
    return "{scene," + "|".join(pairs) + "}" if pairs else None
