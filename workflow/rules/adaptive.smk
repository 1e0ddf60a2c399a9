# Ensembles that stop when the answer is precise enough (issue 14). A scene with a `target:` runs its
# seeds block as the first batch; after each batch the checkpoint decide_batch reads the extracts of
# every run so far and writes <scene>/target/batch_<k>.json: stop (target met, or max_count reached)
# or the next batch's seeds. scene_seeds() (common.smk) walks these decisions, so the gather, grains.nc
# and everything per seed see the batches the decisions requested. The trail of decisions goes into
# summary.json and the report; the planning table (every scene, adaptive or not) gives the packings
# and core-hours a relative SE of 10 %, 5 %, 2 %, 1 % needs.


def batch_inputs(wildcards):
    """The extracts of batches 0…k (k = the batch wildcard) and the decision after batch k − 1."""
    k = int(wildcards.batch)
    batches = target_batches(wildcards.scene, upto=k)
    inputs = {"extracts": [extract_file(wildcards.scene, seed) for batch in batches for seed in batch]}
    if k > 0:
        inputs["previous"] = decision_file(wildcards.scene, k - 1)
    return inputs


# A local job (on SLURM: the login node): it reads small JSON files, and each batch waits for it.
# Its params are the target and the seeds block: a changed target redoes the decisions (they are
# cheap), and through them only what reads the decisions, never a packing.
checkpoint decide_batch:
    input:
        unpack(batch_inputs),
    output:
        study_path("{scene}/target/batch_{batch}.json"),
    log:
        study_path("{scene}/logs/decide_batch/{batch}.log"),
    params:
        target=lambda w: scene_target(w.scene),
        first_seed=lambda w: first_seed(w.scene),
    localrule: True
    threads: 1
    script:
        "../scripts/decide_batch.py"


def trail_inputs(wildcards):
    seeds = scene_seeds(wildcards.scene)
    return {
        "decisions": scene_decisions(wildcards.scene),
        "ensemble": ensemble_path(wildcards.scene),
        "benchmarks": [simulate_benchmark_file(wildcards.scene, seed) for seed in seeds],
    }


rule target_trail:
    input:
        unpack(trail_inputs),
    output:
        trail=study_path("{scene}/target/trail.json"),
        table=report(
            study_path("{scene}/tables/target_trail.csv"),
            caption="../report/target_trail.rst",
            category="Ensemble size",
            subcategory="Stopping",
            labels={"scene": "{scene}", "table": "decision trail"},
        ),
        figure=report(
            study_path("{scene}/figures/target_se.png"),
            caption="../report/target_se.rst",
            category="Ensemble size",
            subcategory="Stopping",
            labels={"scene": "{scene}", "figure": "SE against M and CPU-hours"},
        ),
    log:
        study_path("{scene}/logs/target_trail.log"),
    threads: 1
    script:
        "../scripts/target_trail.py"


def planning_inputs(wildcards):
    """Every scene's ensemble.nc and the simulate benchmarks of its seeds (named by scene)."""
    inputs = {f"ensemble_{scene}": ensemble_path(scene) for scene in SCENES}
    for scene in SCENES:
        inputs[f"benchmarks_{scene}"] = [simulate_benchmark_file(scene, seed) for seed in scene_seeds(scene)]
    return inputs


rule planning:
    input:
        unpack(planning_inputs),
    output:
        table=report(
            study_path("tables/planning.csv"),
            caption="../report/planning.rst",
            category="Ensemble size",
            subcategory="Planning",
            labels={"table": "M and core-hours for a relative SE"},
        ),
    log:
        study_path("logs/planning.log"),
    params:
        scenes={scene: scene_case(scene) for scene in SCENES},
        points={scene: list(scene_measurement(scene)["points"]) for scene in SCENES},
    threads: 1
    script:
        "../scripts/planning.py"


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
