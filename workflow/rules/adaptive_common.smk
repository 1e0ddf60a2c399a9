# Helpers of workflow/rules/adaptive.smk: the inputs of the batch decisions, the trail and the
# planning table, the targets for rule all and for summary.json (the seed walk itself is
# scene_seeds() in common.smk).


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


def target_trails():
    """The trail of every adaptive scene (summary.json reads them)."""
    return [study_path(f"{scene}/target/trail.json") for scene in ADAPTIVE_SCENES]


def adaptive_targets():
    """Every output of this file, for rule all."""
    per_scene = [
        study_path(f"{scene}/{name}")
        for scene in ADAPTIVE_SCENES
        for name in ("target/trail.json", "tables/target_trail.csv", "figures/target_se.png")
    ]
    return per_scene + [study_path("tables/planning.csv")]
