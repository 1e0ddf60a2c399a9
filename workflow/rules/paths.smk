# File names: the study's folder results/<study>/ and the name of every file the rules' input
# functions and the target lists build, with the wildcards in them; at start, the check for results
# of the layout before studies (tools/migrate_layout.py moves them).
import importlib.util
import os

from granular.io.vtk_files import PARTS as VTK_PARTS  # one VTK file per part, seed and state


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


def run_file(scene, seed):
    return study_path(f"{scene}/runs/{seed}.npz")


def simulate_benchmark_file(scene, seed):
    """The simulate job's Snakemake benchmark: the only timing a failed run has."""
    return study_path(f"{scene}/benchmarks/simulate/{seed}.tsv")


def extract_file(scene, seed):
    return study_path(f"{scene}/extract/{seed}.json")


def ensemble_path(scene):
    return study_path(f"{scene}/ensemble.nc")


def decision_file(scene, batch):
    return study_path(f"{scene}/target/batch_{batch}.json")


def scene_script():
    # a plain path, not workflow.source_path(): the scene imports its sibling modules in yade/
    return os.path.join(workflow.basedir, "yade", "scene.py")


def application_ensemble():
    return ensemble_path(config["analysis"]["application"]["scene"])


def application_analysis():
    return study_path(f"{config['analysis']['application']['scene']}/analysis.json")


def deposit_files(scene, seed):
    """{state, status} of the scene's deposit for a seed ({} in Case 1)."""
    dep = scene_deposition(scene)
    if dep is None:
        return {}
    return {
        "deposit": study_path(f"deposits/{dep}/{seed}.yade.gz"),
        "deposit_status": study_path(f"deposits/{dep}/{seed}.json"),
    }


def simulate_inputs(wildcards):
    return {
        "config": study_path(f"{wildcards.scene}/scene.json"),
        "scene": scene_script(),
        **deposit_files(wildcards.scene, wildcards.seed),
    }


def deposit_output(path):
    """A deposit is kept (yade.keep_deposits, the default) or temporary. A temporary one made again
    for one scene is new input to every scene that shares it, so Snakemake reruns them all."""
    return path if config["yade"]["keep_deposits"] else temp(path)
