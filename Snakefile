# Ensemble DEM study of stress statistics in a 2D granular half-space (docs/science.md).
# Scenes × seeds → YADE run files → per-run extracts → <scene>/ensemble.nc → analysis → report, all
# under results/<study>/ (the config's `study:`); run files → <scene>/grains.nc (every grain) → the
# spatial correlation and the measured frame; run files → VTK files for ParaView. A scene with a
# `target:` grows batch by batch until its means are precise enough (the checkpoint decide_batch).
# One rule file per stage: simulate, extract, gather, analyse, report, export (workflow/rules/).
from snakemake.utils import min_version

min_version("9.0")


if not config:  # --configfile replaces the default instead of being merged into it

    configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


# The helpers (functions and variables only), in the order their top-level code needs: the config
# checked and its defaults filled, file names, the scenes, their seeds, the target lists.
include: "workflow/rules/checks.smk"
include: "workflow/rules/paths.smk"
include: "workflow/rules/scenes.smk"
include: "workflow/rules/seeds.smk"
include: "workflow/rules/targets.smk"
include: "workflow/rules/deposits.smk"
# The rules, stage by stage.
include: "workflow/rules/simulate.smk"
include: "workflow/rules/extract.smk"
include: "workflow/rules/gather.smk"
include: "workflow/rules/analyse.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/export.smk"
# The plan of packing jobs the console progress reads (run.sh's watcher), written when a run starts.
include: "workflow/rules/progress.smk"


# On a cluster (profiles/slurm) only the jobs that simulate a packing, extract it, or read every
# grain of the study go to the scheduler: simulate, extract (one job with it, the group `packing`),
# deposit, gather_grains, correlate_scene and band_samples (grains.nc: minutes and GBs at the paper
# config's size). Every other rule runs in seconds and runs where Snakemake runs (the login node), instead
# of waiting in the queue. A new rule belongs here unless it is as heavy (tests/test_slurm.py
# checks that every rule is one or the other).
localrules:
    all,
    scene_config,
    deposition_config,
    gather,
    failed_runs,
    analyse_scene,
    response_scene,
    target_trail,
    application,
    independence,
    summary,
    planning,
    stability_table,
    stability,
    knob_study,
    knobs,
    protocol_study,
    plot_scene,
    plot_packing,
    plot_study,
    plot_independence,
    band_tests,
    plot_bands,
    band_planning,
    vtk,
    vtk_series,
    vtk_frames,


rule all:
    input:
        all_ensembles(),
        analysis_targets(),
        adaptive_targets(),
        grains_targets(),
        stability_targets(),
        knob_targets(),
        protocol_targets(),
        vtk_targets(),
