# Ensembles that stop when the answer is precise enough. A scene with a `target:` runs its
# seeds block as the first batch; after each batch the checkpoint decide_batch reads the extracts of
# every run so far and writes <scene>/target/batch_<k>.json: stop (target met, or max_count reached)
# or the next batch's seeds. scene_seeds() (common.smk) walks these decisions, so the gather, grains.nc
# and everything per seed see the batches the decisions requested. The trail of decisions goes into
# summary.json and the report; the planning table (every scene, adaptive or not) gives the packings
# and core-hours a relative SE of 10 %, 5 %, 2 %, 1 % needs.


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
