# Numerical checks of the scene: the stability matrix (config/stability.yaml) and the
# error-against-cost study of the numerical knobs (config/knobs.yaml). Both read every scene's
# ensemble.nc (and the run files, for the radii and weight that the checks need, and the simulate
# benchmarks, the only timing of a failed run). Their seed lists are functions: the rules exist in
# every config, and a scene with a target knows its seeds only from its checkpoints (adaptive.smk).


rule stability_table:
    input:
        ensembles=all_ensembles(),
        runs=lambda w: per_run_files(run_file, SCENES),
        benchmarks=lambda w: per_run_files(simulate_benchmark_file, SCENES),
    output:
        table=report(
            study_path("tables/stability.csv"),
            caption="../report/stability.rst",
            category="Numerics",
            subcategory="Stability",
            labels={"table": "stability matrix"},
        ),
    log:
        study_path("logs/stability_table.log"),
    params:
        scenes={scene: stability_keys(scene) for scene in SCENES},
        seeds=lambda w: {scene: scene_seeds(scene) for scene in SCENES},
    threads: 1
    script:
        "../scripts/stability_table.py"


rule knob_study:
    input:
        ensembles=[ensemble_path(scene) for scene in knob_scenes()],
        # the CPU time of a failed run, which its run file does not have
        benchmarks=lambda w: per_run_files(simulate_benchmark_file, knob_scenes()),
    output:
        table=report(
            study_path("tables/knobs.csv"),
            caption="../report/knobs.rst",
            category="Numerics",
            subcategory="Knobs",
            labels={"table": "knobs: error vs cost"},
        ),
        figure=report(
            study_path("figures/knobs.png"),
            caption="../report/knobs.rst",
            category="Numerics",
            subcategory="Knobs",
            labels={"figure": "knobs: error vs cost"},
        ),
    log:
        study_path("logs/knob_study.log"),
    params:
        scenes={scene: scene_simulation(scene) for scene in knob_scenes()},
        seeds=lambda w: {scene: scene_seeds(scene) for scene in knob_scenes()},
        default_scene=f"{KNOB_PREFIX}default",
    threads: 1
    script:
        "../scripts/knob_study.py"


rule stability:
    input:
        study_path("tables/stability.csv"),


rule knobs:
    input:
        knob_targets(),
