"""Helpers shared by the rules: config validation, scene and seed lists, file names."""
import glob
import os

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate


# The whole config first (errors name the full key path), then each block against its own schema:
# snakemake's validate fills `default:` values only through direct properties, not through $ref.
validate(config, "../schemas/config.schema.yaml")
for _scene in config["scenes"].values():
    validate(_scene["simulation"], "../schemas/simulation.schema.yaml")
    validate(_scene["measurement"], "../schemas/measurement.schema.yaml")
validate(config.setdefault("analysis", {}), "../schemas/analysis.schema.yaml")

SCENES = list(config["scenes"])
STUDY = config["study"]


def results_dir():
    """results/<study>: everything this config makes goes under it, so studies never share files."""
    return f"results/{STUDY}"


def study_path(path):
    """`path` under results/<study>/, e.g. study_path("{scene}/runs/{seed}.npz") for a rule."""
    return f"{results_dir()}/{path}"


# Outputs of the layout before studies (everything straight under results/): a scene's folder
# results/<scene>/ and the study's files. None of these paths exists in the layout of studies,
# where results/ holds only study folders.
OLD_LAYOUT_FILES = ("*/runs/*.npz", "*/extract/*.json", "*/ensemble.nc", "*/scene.json", "summary.json",
                    "application.json", "report.html", "tables/*.csv", "figures/*.png", "logs/*.log")


def old_layout_entries():
    """The entries of results/ that belong to the layout before studies (sorted), e.g. results/case1."""
    found = set()
    for pattern in OLD_LAYOUT_FILES:
        for path in glob.glob(os.path.join("results", pattern)):
            found.add("/".join(path.split(os.sep)[:2]))
    return sorted(found)


def old_layout_message(entries):
    target = results_dir()
    return (
        f"results/ is laid out the old way, without a study folder: {', '.join(entries)}.\n"
        f"Every config now writes under results/<study>/ (this config's study: {STUDY!r} -> {target}/), "
        "so these would be ignored and recomputed. Nothing was run, moved or deleted. Move them into "
        "the folder of the study that made them (config/config.yaml: default, smoke.yaml: smoke, "
        "stability.yaml: stability, knobs.yaml: knobs, paper.yaml: paper); if that is this config:\n"
        f"    mkdir -p {target} && mv {' '.join(entries)} {target}/\n"
        "then run the same command again (mv keeps the files' times: finished runs are not redone)."
    )


_old_entries = old_layout_entries()
if _old_entries:
    raise WorkflowError(old_layout_message(_old_entries))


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
    return study_path(f"{scene}/runs/{seed}.npz")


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
