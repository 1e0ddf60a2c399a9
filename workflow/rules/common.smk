"""Helpers shared by the rules: config validation, scene and seed lists, file names."""
import os

from snakemake.utils import validate


# The whole config first (errors name the full key path), then each block against its own schema:
# snakemake's validate fills `default:` values only through direct properties, not through $ref.
validate(config, "../schemas/config.schema.yaml")
for _scene in config["scenes"].values():
    validate(_scene["simulation"], "../schemas/simulation.schema.yaml")
    validate(_scene["measurement"], "../schemas/measurement.schema.yaml")
validate(config.setdefault("analysis", {}), "../schemas/analysis.schema.yaml")

SCENES = list(config["scenes"])


wildcard_constraints:
    scene="|".join(SCENES),
    seed=r"\d+",


def scene_config(scene):
    return config["scenes"][scene]


def scene_case(scene):
    return scene_config(scene)["case"]


def scene_seeds(scene):
    seeds = scene_config(scene)["seeds"]
    return list(range(seeds["first"], seeds["first"] + seeds["count"]))


def simulate_resource(scene, name):
    """A YADE job's runtime_minutes or mem_mb: the scene's own value, else the yade: default."""
    return scene_config(scene).get(name, config["yade"][name])


def scene_simulation(scene):
    return scene_config(scene)["simulation"]


def scene_measurement(scene):
    return scene_config(scene)["measurement"]


def run_file(scene, seed):
    return f"results/{scene}/runs/{seed}.npz"


def extract_file(scene, seed):
    return f"results/{scene}/extract/{seed}.json"


def ensemble_path(scene):
    return f"results/{scene}/ensemble.nc"


def scene_extracts(wildcards):
    return [extract_file(wildcards.scene, seed) for seed in scene_seeds(wildcards.scene)]


def scene_script():
    # a plain path, not workflow.source_path(): the scene imports its sibling modules in yade/
    return os.path.join(workflow.basedir, "yade", "scene.py")


def all_ensembles():
    return [ensemble_path(scene) for scene in SCENES]


def application_ensemble():
    return ensemble_path(config["analysis"]["application"]["scene"])


def case_category(wildcards):
    return f"Case {scene_case(wildcards.scene)}"


def analysis_targets():
    """Every final output of the analysis and the report (for rule all)."""
    per_scene = [
        f"results/{scene}/figures/{name}.png"
        for scene in SCENES
        for name in ("pdfs", "profile", "error_vs_cpu", "packing")
    ]
    return per_scene + [
        "results/summary.json",
        "results/tables/components.csv",
        "results/tables/scenes.csv",
        "results/tables/rotation.csv",
        "results/tables/bp_points.csv",
        "results/tables/bp_regression.csv",
        "results/tables/application.csv",
        "results/tables/failed_runs.csv",
        "results/figures/b_vs_P.png",
        "results/figures/application.png",
    ]
