# Analyse: the datasets → every table and JSON of the study, in four parts (a figure that a study's
# script draws beside its table comes with it: target_se.png, knobs.png, protocols.png).
# - Per scene: the analysis of ensemble.nc; the spatial correlation of grains.nc (the cell stress
#   along the bands at the control heights, the buried frame as sliding windows).
# - Adaptive ensembles: a scene with a `target:` runs its seeds block as the first batch; after each
#   batch the checkpoint decide_batch reads the extracts of every run so far and writes
#   <scene>/target/batch_<k>.json: stop (target met, or max_count reached) or the next batch's seeds.
#   scene_seeds() (seeds.smk) walks these decisions, so the gather, grains.nc and everything per seed
#   see the batches the decisions requested; the trail of decisions goes into summary.json and the
#   report.
# - The study: the buried-frame application, the independence tables, the summary, the planning
#   table (every scene, adaptive or not: the packings and core-hours a relative SE of 10 %, 5 %,
#   2 %, 1 % needs).
# - The numerical checks (the stability matrix, config/stability.yaml; the error-against-cost study
#   of the numerical knobs, config/knobs.yaml) and the Case 2 protocol study (config key
#   studies.protocols: scenes that share one deposition and differ in the footing protocol, compared
#   against the push speed, src/granular/studies/protocols.py).


rule analyse_scene:
    input:
        ensemble=study_path("{scene}/ensemble.nc"),
    output:
        analysis=study_path("{scene}/analysis.json"),
        convergence=study_path("{scene}/tables/convergence.csv"),
    log:
        study_path("{scene}/logs/analyse_scene.log"),
    params:
        analysis=analysis_keys("level", "seed", "ks_mc", "load_level"),
    threads: 1
    script:
        "../scripts/analyse_scene.py"


# Case 2: the footing's response (the load by depth, the band profiles, the structure under the
# footing; src/granular/analysis/response.py).
rule response_scene:
    input:
        ensemble=study_path("{scene}/ensemble.nc"),
        analysis=study_path("{scene}/analysis.json"),
    output:
        load_table=report(
            study_path("{scene}/tables/load_by_depth.csv"),
            caption="../report/load_by_depth_table.rst",
            category=case_category,
            subcategory="Response to the footing",
            labels={"scene": "{scene}", "table": "load fraction by depth"},
        ),
        load_figure=report(
            study_path("{scene}/figures/load_by_depth.png"),
            caption="../report/load_by_depth.rst",
            category=case_category,
            subcategory="Response to the footing",
            labels={"scene": "{scene}", "figure": "load fraction by depth"},
        ),
        profile_table=report(
            study_path("{scene}/tables/response_profile.csv"),
            caption="../report/response_profile_table.rst",
            category=case_category,
            subcategory="Response to the footing",
            labels={"scene": "{scene}", "table": "band profiles"},
        ),
        profile_figure=report(
            study_path("{scene}/figures/response_profile.png"),
            caption="../report/response_profile.rst",
            category=case_category,
            subcategory="Response to the footing",
            labels={"scene": "{scene}", "figure": "band profiles"},
        ),
        structure_table=report(
            study_path("{scene}/tables/structure.csv"),
            caption="../report/structure_table.rst",
            category=case_category,
            subcategory="Structure under the footing",
            labels={"scene": "{scene}", "table": "structure per packing"},
        ),
        structure_figure=report(
            study_path("{scene}/figures/structure.png"),
            caption="../report/structure.rst",
            category=case_category,
            subcategory="Structure under the footing",
            labels={"scene": "{scene}", "figure": "Sigma_zz against the lattice angle"},
        ),
    log:
        study_path("{scene}/logs/response_scene.log"),
    params:
        analysis=analysis_keys("level", "load_level"),
    threads: 1
    script:
        "../scripts/response_scene.py"


rule correlate_scene:
    input:
        grains=study_path("{scene}/grains.nc"),
        ensemble=study_path("{scene}/ensemble.nc"),
    output:
        json=study_path("{scene}/correlation.json"),
        correlogram=study_path("{scene}/tables/correlogram.csv"),
    log:
        study_path("{scene}/logs/correlate_scene.log"),
    benchmark:
        study_path("{scene}/benchmarks/correlate_scene.tsv")
    params:
        analysis=analysis_keys("correlation", "level", "seed", "load_level"),
        application={k: config["analysis"]["application"][k] for k in ("n_values", "quantile", "trials")},
        measurement=lambda w: scene_measurement(w.scene),
    threads: 1
    script:
        "../scripts/correlate_scene.py"


# The pooled band samples (hypothesis (iv) with every grain of each control-height band): the
# samples stream every grain (heavy, like correlate_scene); their tests read only the band grains.
BAND_SAMPLE_KEYS = ("band_half_height_D", "wall_clearance", "region_edges")


rule band_samples:
    input:
        grains=study_path("{scene}/grains.nc"),
        ensemble=study_path("{scene}/ensemble.nc"),
    output:
        bands=study_path("{scene}/bands.nc"),
    log:
        study_path("{scene}/logs/band_samples.log"),
    benchmark:
        study_path("{scene}/benchmarks/band_samples.tsv")
    params:
        # the keys that make the sample (a changed bootstrap reruns the tests only)
        bands={k: v for k, v in config["analysis"]["bands"].items() if k in BAND_SAMPLE_KEYS},
        load_level=config["analysis"]["load_level"],
        measurement=lambda w: scene_measurement(w.scene),
    threads: 1
    script:
        "../scripts/band_samples.py"


rule band_tests:
    input:
        bands=study_path("{scene}/bands.nc"),
    output:
        json=study_path("{scene}/band_tests.json"),
        table=report(
            study_path("{scene}/tables/band_tests.csv"),
            caption="../report/band_tests_table.rst",
            category=case_category,
            subcategory="Band distributions",
            labels={"scene": "{scene}", "table": "band tests"},
        ),
    log:
        study_path("{scene}/logs/band_tests.log"),
    benchmark:
        study_path("{scene}/benchmarks/band_tests.tsv")
    params:
        analysis=analysis_keys("bands", "level", "seed"),
        units={k: config["analysis"]["correlation"][k] for k in ("block_grains", "min_units")},
    threads: 1
    script:
        "../scripts/band_tests.py"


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


rule application:
    input:
        ensemble=application_ensemble(),
        # the scene's analysis: the fixed principal frame of the point (one θ for analysis and application)
        analysis=application_analysis(),
    output:
        json=study_path("application.json"),
        table=report(
            study_path("tables/application.csv"),
            caption="../report/application_table.rst",
            category="Application",
            labels={"table": "CV95 against N"},
        ),
    log:
        study_path("logs/application.log"),
    params:
        analysis=analysis_keys("application", "seed", "level"),
    threads: 1
    script:
        "../scripts/run_application.py"


rule independence:
    input:
        correlations=expand(study_path("{scene}/correlation.json"), scene=GRAIN_SCENES),
        ensembles=all_ensembles(),
        analyses=expand(study_path("{scene}/analysis.json"), scene=SCENES),
    output:
        json=study_path("independence.json"),
        correlation=report(
            study_path("tables/correlation.csv"),
            caption="../report/correlation_table.rst",
            category="Independence",
            labels={"table": "correlation lengths"},
        ),
        normal_shear=report(
            study_path("tables/normal_shear.csv"),
            caption="../report/normal_shear.rst",
            category="Independence",
            labels={"table": "normal-shear correlation (iii)"},
        ),
        frame=report(
            study_path("tables/frame.csv"),
            caption="../report/frame_table.rst",
            category="Application",
            labels={"table": "measured frame CV95 against N"},
        ),
        packing_sample=report(
            study_path("tables/packing_sample.csv"),
            caption="../report/packing_sample.rst",
            category="Independence",
            labels={"table": "packing sample against the ensemble"},
        ),
    log:
        study_path("logs/independence.log"),
    params:
        analysis=analysis_keys("correlation", "level", "seed"),
        scenes=SCENES,
    threads: 1
    script:
        "../scripts/independence.py"


rule summary:
    input:
        scenes=expand(study_path("{scene}/analysis.json"), scene=SCENES),
        application=study_path("application.json"),
        # the decision trail of every scene with a target (decide_batch, target_trail)
        targets=target_trails(),
    output:
        summary=study_path("summary.json"),
        components=report(
            study_path("tables/components.csv"),
            caption="../report/components.rst",
            category="Numerics",
            subcategory="Tables",
            labels={"table": "points and components"},
        ),
        scenes=report(
            study_path("tables/scenes.csv"),
            caption="../report/scenes.rst",
            category="Numerics",
            subcategory="Tables",
            labels={"table": "scenes"},
        ),
        k0_drivers=report(
            study_path("tables/k0_drivers.csv"),
            caption="../report/k0_drivers.rst",
            category="Numerics",
            subcategory="Tables",
            labels={"table": "K0 and the structure"},
        ),
        rotation=report(
            study_path("tables/rotation.csv"),
            caption="../report/rotation.rst",
            category="Numerics",
            subcategory="Tables",
            labels={"table": "principal-axis rotation"},
        ),
        bp_points=study_path("tables/bp_points.csv"),
        bp_regression=report(
            study_path("tables/bp_regression.csv"),
            caption="../report/bp_regression.rst",
            category="Numerics",
            subcategory="Tables",
            labels={"table": "b-P regression"},
        ),
    log:
        study_path("logs/summary.log"),
    params:
        analysis=analysis_keys("level"),
    threads: 1
    script:
        "../scripts/summarise.py"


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


rule band_planning:
    input:
        unpack(band_planning_inputs),
    output:
        table=report(
            study_path("tables/band_planning.csv"),
            caption="../report/band_planning.rst",
            category="Ensemble size",
            subcategory="Planning",
            labels={"table": "M and core-hours for an interval on k and the mean ratio"},
        ),
    log:
        study_path("logs/band_planning.log"),
    params:
        scenes={scene: scene_case(scene) for scene in GRAIN_SCENES},
        targets=config["analysis"]["bands"]["targets"],
    threads: 1
    script:
        "../scripts/band_planning.py"


# The stability matrix and the knob study read every scene's ensemble.nc (and the run files, for
# the radii and weight that the checks need, and the simulate benchmarks, the only timing of a failed
# run). Their seed lists are functions: the rules exist in every config, and a scene with a target
# knows its seeds only from its checkpoints.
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
        default_scene=knob_default_scene(),
    threads: 1
    script:
        "../scripts/knob_study.py"


# Names to ask for on the command line: `snakemake … --configfile config/stability.yaml stability`,
# `… --configfile config/knobs.yaml knobs` (the config files say how).
rule stability:
    input:
        study_path("tables/stability.csv"),


rule knobs:
    input:
        knob_targets(),


rule protocol_study:
    input:
        ensembles=[ensemble_path(scene) for scene in protocol_scenes()],
        analyses=[study_path(f"{scene}/analysis.json") for scene in protocol_scenes()],
    output:
        table=report(
            study_path("tables/protocols.csv"),
            caption="../report/protocols.rst",
            category="Case 2 protocols",
            labels={"table": "protocols"},
        ),
        steps=report(
            study_path("tables/protocol_steps.csv"),
            caption="../report/protocol_steps.rst",
            category="Case 2 protocols",
            labels={"table": "speed steps (plateau)"},
        ),
        figure=report(
            study_path("figures/protocols.png"),
            caption="../report/protocols.rst",
            category="Case 2 protocols",
            labels={"figure": "state at the stop against the push speed"},
        ),
    log:
        study_path("logs/protocol_study.log"),
    params:
        scenes=protocol_scenes(),
        mean_diameter=lambda w: scene_simulation(protocol_scenes()[0])["mean_diameter"],
    threads: 1
    script:
        "../scripts/protocol_study.py"
