# VTK files for ParaView (granular/vtk_export.py, README "Looking at a packing"): per chosen seed
# (config `vtk.seeds`) and recorded state, grains, contacts and boundaries, from the run file.
from granular.vtk_export import PARTS as VTK_PARTS


wildcard_constraints:
    state="final|preload",


def vtk_seeds(scene):
    """The scene's seeds that get VTK files (config vtk.seeds, among the seeds of its seeds block)."""
    chosen = config.get("vtk", {}).get("seeds", "first")
    if chosen == "none":
        return []
    if chosen == "first":
        return [first_seed(scene)]
    return [seed for seed in first_batch(scene) if seed in chosen]


def vtk_targets():
    """Every VTK file, for rule all: state final of every chosen seed, and preload in Case 2."""
    files = []
    for scene in config["scenes"]:
        states = ["preload", "final"] if scene_case(scene) == 2 else ["final"]
        for seed in vtk_seeds(scene):
            for state in states:
                files += [study_path(f"{scene}/vtk/{seed}_{state}_{part}.vtu") for part in VTK_PARTS]
    return files


rule vtk:
    input:
        run=study_path("{scene}/runs/{seed}.npz"),
    output:
        **{part: study_path(f"{{scene}}/vtk/{{seed}}_{{state}}_{part}.vtu") for part in VTK_PARTS},
    log:
        study_path("{scene}/logs/vtk/{seed}_{state}.log"),
    params:
        mean_diameter=lambda w: scene_simulation(w.scene)["mean_diameter"],
    threads: 1
    script:
        "../scripts/write_vtk.py"
