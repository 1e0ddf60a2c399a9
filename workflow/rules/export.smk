# Export: VTK files for ParaView (src/granular/io/vtk_files.py, README "Looking at a packing"), not
# part of the report: per chosen seed (config `vtk.seeds`) and recorded state, grains, contacts and
# boundaries, from the run file.


wildcard_constraints:
    state="final|preload",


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
