# Helpers shared by the rules: config validation, scene and seed lists, file names, and the config
# keys each rule is given as params. A job reruns when its params change, so each gets only the keys
# it reads.
import importlib.util
import json
import math
import os
import re
import sys

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from granular.io.yade_modules import scene_module  # noqa: E402  (yade/*.py that need numpy only)


def validate_naming_the_key(data, schema):
    """snakemake.utils.validate, with the first line of its error naming the key as the config file
    spells it (scenes.case1.target.relative_se: …); the schema's full message follows."""
    try:
        validate(data, schema)
    except WorkflowError as err:
        where = re.search(r"^On instance((?:\[[^\]]+\])+):", str(err), re.M)
        if where is None:
            raise
        key = ".".join(part.strip("'\"") for part in re.findall(r"\[([^\]]+)\]", where.group(1)))
        problem = re.search(r"^ValidationError: (.*)$", str(err), re.M)
        raise WorkflowError(
            f"Error validating config file: {key}: {problem.group(1) if problem else 'invalid'}\n{err}"
        ) from None


# The whole config first (errors name the full key path), then each block against its own schema:
# snakemake's validate fills `default:` values only through direct properties, not through $ref.
validate_naming_the_key(config, "../schemas/config.schema.yaml")

# A scene's `simulation:` block is its physics and the run's identity: it is written to scene.json,
# which every simulate job reads and whose hash each run file records (config_hash). Print settings
# are not part of it: they live under `yade:` and reach YADE outside the scene config, so changing
# one reruns nothing. simulation.schema.yaml still gives YADE a default for these keys (YADE fills
# it for a scene config without them); the workflow removes that default again below.
PRINT_SETTINGS = ("progress_interval_s",)


def check_no_print_settings_in_scenes(scenes):
    for name, scene in scenes.items():
        for key in PRINT_SETTINGS:
            if key in scene["simulation"]:
                raise WorkflowError(
                    f"scenes.{name}.simulation.{key}: a print setting, not part of the scene (it would "
                    f"make every packing rerun when changed); set yade.{key} instead"
                )


check_no_print_settings_in_scenes(config["scenes"])
for _scene in config["scenes"].values():
    validate(_scene["simulation"], "../schemas/simulation.schema.yaml")
    validate(_scene["measurement"], "../schemas/measurement.schema.yaml")
    for _key in PRINT_SETTINGS:
        _scene["simulation"].pop(_key, None)
    if "target" in _scene:
        validate(_scene["target"], "../schemas/target.schema.yaml")
validate(config.setdefault("analysis", {}), "../schemas/analysis.schema.yaml")

SCENES = list(config["scenes"])
STUDY = config["study"]


# Values the schema accepts but that cannot describe a runnable study: each check names the key and
# stops the run before any job (tests/test_config.py).
SOLID_FRACTION_FLOOR = 0.5  # a settled 2D disk packing is denser (≈ 0.8): H_max bounds any surface


def max_settled_height(sim):
    """Upper bound of the settled height: the scene's expected disk area (yade/disks.py) over L × 0.5."""
    return scene_module("disks").expected_disk_area(sim) / (sim["box_width"] * SOLID_FRACTION_FLOOR)


def check_case_matches_loading(scenes):
    """Case 2 is the footing case: its scene needs simulation.loading, and a Case 1 scene must not
    have one (else a `case: 2` scene would silently run as Case 1, or the reverse)."""
    for name, scene in scenes.items():
        has = "loading" in scene["simulation"]
        if scene["case"] == 2 and not has:
            raise WorkflowError(
                f"scenes.{name}.simulation.loading: missing; a case: 2 scene is the "
                "footing case and needs loading (friction_deg, footing_width, surface_load)"
            )
        if scene["case"] == 1 and has:
            raise WorkflowError(
                f"scenes.{name}.simulation.loading: a case: 1 scene has no footing; remove loading or set case: 2"
            )


def check_points_inside_packing(scenes):
    """Every control point (and its mirror) strictly inside the box and below the highest surface
    the N grains could make."""
    for name, scene in scenes.items():
        sim = scene["simulation"]
        half, top = sim["box_width"] / 2, max_settled_height(sim)
        for point, (x, h) in scene["measurement"]["points"].items():
            key = f"scenes.{name}.measurement.points.{point}"
            if not abs(x) < half:
                raise WorkflowError(
                    f"{key}: x = {x} m is outside the box (side walls at ±{half:g} m, simulation.box_width)"
                )
            if not h > 0:
                raise WorkflowError(f"{key}: h = {h} m is not above the floor (h = 0)")
            if not h < top:
                raise WorkflowError(
                    f"{key}: h = {h} m is above any possible surface: {sim['n_particles']} grains of "
                    f"D = {sim['mean_diameter']:g} m in a box {sim['box_width']:g} m wide settle below "
                    f"{top:.4g} m even at solid fraction {SOLID_FRACTION_FLOOR}"
                )


def check_control_volume_fits_packing(scenes):
    """The control volume V^c (m²) is a square of side √V^c around each point: it must fit across the
    box (side < box_width) and below the highest surface the grains could make (side < max_settled_height),
    else Σ^c = σ^m V^c describes a region larger than the packing (a value in the wrong unit, e.g.)."""
    for name, scene in scenes.items():
        sim, vc = scene["simulation"], scene["measurement"]["control_volume"]
        side, width, top = math.sqrt(vc), sim["box_width"], max_settled_height(sim)
        key = f"scenes.{name}.measurement.control_volume"
        if not side < width:
            raise WorkflowError(
                f"{key}: {vc:g} m² is a square of side {side:.4g} m, not narrower than the box "
                f"(simulation.box_width = {width:g} m)"
            )
        if not side < top:
            raise WorkflowError(
                f"{key}: {vc:g} m² is a square of side {side:.4g} m, taller than any possible packing: "
                f"{sim['n_particles']} grains of D = {sim['mean_diameter']:g} m in a box {width:g} m wide "
                f"settle below {top:.4g} m even at solid fraction {SOLID_FRACTION_FLOOR}"
            )


def check_footing_fits_box(scenes):
    for name, scene in scenes.items():
        loading = scene["simulation"].get("loading")
        if loading and not loading["footing_width"] < scene["simulation"]["box_width"]:
            raise WorkflowError(
                f"scenes.{name}.simulation.loading.footing_width: {loading['footing_width']} m is not "
                f"narrower than the box (simulation.box_width = {scene['simulation']['box_width']} m)"
            )


def check_named_references(cfg):
    """Names that point at other parts of the config: the packing sample's control point and the
    application's scene and point."""
    for name, scene in cfg["scenes"].items():
        sample = scene["measurement"].get("packing_sample")
        if sample and sample["point"] not in scene["measurement"]["points"]:
            raise WorkflowError(
                f"scenes.{name}.measurement.packing_sample.point: {sample['point']!r} is not a control "
                f"point of scene {name!r} (measurement.points: {', '.join(scene['measurement']['points'])})"
            )
    app = cfg["analysis"]["application"]  # filled with the schema's defaults by validate
    scene = app["scene"]
    if scene not in cfg["scenes"]:
        raise WorkflowError(
            f"analysis.application.scene: {scene!r} is not a scene of this config "
            f"(scenes: {', '.join(cfg['scenes'])})"
        )
    point = app["point"]
    if point not in cfg["scenes"][scene]["measurement"]["points"]:
        raise WorkflowError(
            f"analysis.application.point: {point!r} is not a control point of scene "
            f"{scene!r} (measurement.points: "
            f"{', '.join(cfg['scenes'][scene]['measurement']['points'])})"
        )


def check_targets(cfg):
    """A target's points are the scene's control points, its max_count holds the first batch, and
    the stability matrix and the knob study (whose rules list every seed when the workflow is read,
    workflow/rules/stability.smk) have fixed ensembles."""
    for name, scene in cfg["scenes"].items():
        target = scene.get("target")
        if target is None:
            continue
        key = f"scenes.{name}.target"
        points = scene["measurement"]["points"]
        for point in target.get("points", []):
            if point not in points:
                raise WorkflowError(
                    f"{key}.points: {point!r} is not a control point of scene {name!r} "
                    f"(measurement.points: {', '.join(points)})"
                )
        if target["max_count"] < scene["seeds"]["count"]:
            raise WorkflowError(
                f"{key}.max_count: {target['max_count']} is below the first batch "
                f"(seeds.count = {scene['seeds']['count']})"
            )
        if cfg.get("stability_matrix") or name.startswith("knob_"):
            raise WorkflowError(
                f"{key}: the stability matrix and the knob study run fixed ensembles; remove the target"
            )


check_case_matches_loading(config["scenes"])
check_targets(config)
check_footing_fits_box(config["scenes"])
check_points_inside_packing(config["scenes"])
check_control_volume_fits_packing(config["scenes"])
check_named_references(config)


def results_dir():
    """results/<study>: everything this config makes goes under it, so studies never share files."""
    return f"results/{STUDY}"


def study_path(path):
    """`path` under results/<study>/, e.g. study_path("{scene}/runs/{seed}.npz") for a rule."""
    return f"{results_dir()}/{path}"


def repo_tool(name):
    """tools/<name>.py of this repository, loaded from its file (the import path stays as it is)."""
    spec = importlib.util.spec_from_file_location(name, os.path.join(workflow.basedir, "tools", f"{name}.py"))
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    return tool


# Results of the layout before studies (straight under results/) would be ignored and recomputed:
# stop before any job with the command that moves them (tools/migrate_layout.py, which also does it).
_layout = repo_tool("migrate_layout")
_old_entries = _layout.old_layout_entries()
if _old_entries:
    raise WorkflowError(_layout.old_layout_message(_old_entries, STUDY))


wildcard_constraints:
    scene="|".join(SCENES),
    seed=r"\d+",


def scene_config(scene):
    return config["scenes"][scene]


def scene_case(scene):
    return scene_config(scene)["case"]


def first_batch(scene):
    """seeds.first … seeds.first + seeds.count − 1: the ensemble, or the first batch of a target."""
    seeds = scene_config(scene)["seeds"]
    return list(range(seeds["first"], seeds["first"] + seeds["count"]))


def scene_seeds(scene):
    """The seeds of the scene's ensemble, in order: its seeds block, or for a scene with a target
    every batch the decisions requested (only inside an input function: it waits for the
    checkpoints)."""
    if scene_target(scene) is None:
        return first_batch(scene)
    return [seed for batch in target_batches(scene) for seed in batch]


def first_seed(scene):
    return scene_config(scene)["seeds"]["first"]


def seed_count_bound(scene):
    """The most packings the ensemble can hold: seeds.count, or target.max_count."""
    target = scene_target(scene)
    return target["max_count"] if target else scene_config(scene)["seeds"]["count"]


# Adaptive ensembles (workflow/rules/adaptive.smk): a scene's `target:` grows the ensemble
# batch by batch; the checkpoint decide_batch writes the decision after each batch, and the seeds
# are found by walking those decisions from the first batch on.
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


def decision_file(scene, batch):
    return study_path(f"{scene}/target/batch_{batch}.json")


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


def simulate_resource(scene, name):
    """A YADE job's runtime_minutes or mem_mb: the scene's own value, else the yade: default."""
    return scene_config(scene).get(name, config["yade"][name])


def scene_simulation(scene):
    """The scene's physics: what scene.json holds (and config_hash covers), without `name`."""
    return scene_config(scene)["simulation"]


def scene_measurement(scene):
    return scene_config(scene)["measurement"]


def simulation_keys(scene, *keys):
    """{key: value} of the scene's `simulation:` block, for a job that reads only these keys."""
    return {key: scene_simulation(scene)[key] for key in keys}


def control_point_keys(scene):
    """The measurement keys that name the control points (points, mirror), for the packing picture."""
    measurement = scene_measurement(scene)
    return {key: measurement[key] for key in ("points", "mirror") if key in measurement}


def analysis_keys(*keys):
    """{key: value} of the `analysis:` block, for a job that reads only these keys (a job reruns when
    its params change, and the PDF bins must not rerun the analysis, nor the application's trials the
    plots)."""
    return {key: config["analysis"][key] for key in keys}


def run_file(scene, seed):
    return study_path(f"{scene}/runs/{seed}.npz")


def simulate_benchmark_file(scene, seed):
    """The simulate job's Snakemake benchmark: the only timing a failed run has."""
    return study_path(f"{scene}/benchmarks/simulate/{seed}.tsv")


def per_run_files(path_of, scenes):
    """path_of(scene, seed) for every seed of every scene, scene by scene, seed by seed: the order
    granular.io.snakemake_job.per_run reads them back in."""
    return [path_of(scene, seed) for scene in scenes for seed in scene_seeds(scene)]


def extract_file(scene, seed):
    return study_path(f"{scene}/extract/{seed}.json")


def ensemble_path(scene):
    return study_path(f"{scene}/ensemble.nc")


def scene_extracts(wildcards):
    return [extract_file(wildcards.scene, seed) for seed in scene_seeds(wildcards.scene)]


def scene_script():
    # a plain path, not workflow.source_path(): the scene imports its sibling modules in yade/
    return os.path.join(workflow.basedir, "yade", "scene.py")


def all_ensembles():
    return [ensemble_path(scene) for scene in SCENES]


def application_ensemble():
    return ensemble_path(config["analysis"]["application"]["scene"])


def application_analysis():
    return study_path(f"{config['analysis']['application']['scene']}/analysis.json")


def case_category(wildcards):
    return f"Case {scene_case(wildcards.scene)}"


def analysis_targets():
    """Every final output of the analysis and the report (for rule all)."""
    per_scene = [
        study_path(f"{scene}/figures/{name}.png")
        for scene in SCENES
        for name in ("pdfs", "profile", "error_vs_cpu", "packing")
    ]
    return per_scene + [
        study_path("summary.json"),
        study_path("tables/components.csv"),
        study_path("tables/scenes.csv"),
        study_path("tables/rotation.csv"),
        study_path("tables/bp_points.csv"),
        study_path("tables/bp_regression.csv"),
        study_path("tables/application.csv"),
        study_path("tables/failed_runs.csv"),
        study_path("figures/b_vs_P.png"),
        study_path("figures/application.png"),
    ]
