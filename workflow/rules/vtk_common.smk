# Helpers of workflow/rules/vtk.smk: which seeds get VTK files, and the targets of the workflow.
from granular.io.vtk_files import PARTS as VTK_PARTS


def vtk_seeds(scene):
    """The scene's seeds that get VTK files (config vtk.seeds, among the seeds of its seeds block)."""
    chosen = config.get("vtk", {}).get("seeds", "first")
    if chosen == "none":
        return []
    if chosen == "first":
        return [first_seed(scene)]
    return [seed for seed in first_batch(scene) if seed in chosen]


def vtk_targets():
    """Every VTK file, for the workflow's target list: state final of every chosen seed, and preload in Case 2."""
    files = []
    for scene in config["scenes"]:
        states = ["preload", "final"] if scene_case(scene) == 2 else ["final"]
        for seed in vtk_seeds(scene):
            for state in states:
                files += [study_path(f"{scene}/vtk/{seed}_{state}_{part}.vtu") for part in VTK_PARTS]
    return files
