# Export: VTK files for ParaView (src/granular/io/vtk_files.py, docs/running.md, "Looking at a packing: ParaView"), not
# part of the report: per chosen seed (config `vtk.seeds`) one .vtm per recorded state (grains,
# contacts and boundaries as .vtp pieces) from the run file, and a .pvd listing the states in time
# order; the snapshot runs' frames (yade/FORMAT.md, "Snapshots") as a .pvd per stage.


wildcard_constraints:
    state="final|preload",


rule vtk:
    input:
        run=study_path("{scene}/runs/{seed}.npz"),
    output:
        **{part: study_path(f"{{scene}}/vtk/{{seed}}_{{state}}/{part}.vtp") for part in VTK_PARTS},
        vtm=study_path("{scene}/vtk/{seed}_{state}.vtm"),
    log:
        study_path("{scene}/logs/vtk/{seed}_{state}.log"),
    params:
        mean_diameter=lambda w: scene_simulation(w.scene)["mean_diameter"],
    threads: 1
    script:
        "../scripts/write_vtk.py"


# The packing's time series of its recorded states (Case 2: preload, then final).
rule vtk_series:
    input:
        run=study_path("{scene}/runs/{seed}.npz"),
        states=lambda w: [study_path(f"{w.scene}/vtk/{w.seed}_{state}.vtm") for state in vtk_states(w.scene)],
    output:
        study_path("{scene}/vtk/{seed}.pvd"),
    log:
        study_path("{scene}/logs/vtk/{seed}_series.log"),
    params:
        states=lambda w: vtk_states(w.scene),
    threads: 1
    script:
        "../scripts/write_vtk_series.py"


# A snapshot run's frames of one stage (config scenes.<scene>.snapshots; yade/snapshots.py): one
# .vtm per frame in <seed>_<stage>/ and the .pvd that plays them as a time series (the footing's
# push as a movie).
rule vtk_frames:
    input:
        snapshots=study_path("{scene}/snapshots/{seed}.npz"),
        run=study_path("{scene}/runs/{seed}.npz"),
    output:
        pvd=study_path("{scene}/vtk/{seed}_{stage}.pvd"),
        frames=directory(study_path("{scene}/vtk/{seed}_{stage}")),
    log:
        study_path("{scene}/logs/vtk/{seed}_{stage}.log"),
    wildcard_constraints:
        stage="deposition|footing",
    threads: 1
    script:
        "../scripts/write_vtk_frames.py"
