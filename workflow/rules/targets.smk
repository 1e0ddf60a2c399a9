# The target lists: what the workflow's default target asks for, part by part of the study (a part
# the config does not have gives an empty list), and the file lists the whole-study jobs read.


def all_ensembles():
    return [ensemble_path(scene) for scene in SCENES]


def target_trails():
    """The trail of every adaptive scene (summary.json reads them)."""
    return [study_path(f"{scene}/target/trail.json") for scene in ADAPTIVE_SCENES]


def analysis_targets():
    """Every final output of the analysis and the report (for rule all)."""
    per_scene = [
        study_path(f"{scene}/figures/{name}.png")
        for scene in SCENES
        for name in ("pdfs", "profile", "error_vs_cpu", "packing")
    ]
    per_scene += [  # Case 2: the response to the footing (rule response_scene)
        study_path(f"{scene}/{kind}/{name}.{ext}")
        for scene in SCENES
        if scene_case(scene) == 2
        for name in ("load_by_depth", "response_profile", "structure")
        for kind, ext in (("tables", "csv"), ("figures", "png"))
    ]
    return per_scene + [
        study_path("summary.json"),
        study_path("tables/components.csv"),
        study_path("tables/scenes.csv"),
        study_path("tables/rotation.csv"),
        study_path("tables/k0_drivers.csv"),
        study_path("tables/bp_points.csv"),
        study_path("tables/bp_regression.csv"),
        study_path("tables/application.csv"),
        study_path("tables/failed_runs.csv"),
        study_path("figures/b_vs_P.png"),
        study_path("figures/application.png"),
    ]


def adaptive_targets():
    """The decision trail of every scene with a target and the planning table, for rule all."""
    per_scene = [
        study_path(f"{scene}/{name}")
        for scene in ADAPTIVE_SCENES
        for name in ("target/trail.json", "tables/target_trail.csv", "figures/target_se.png")
    ]
    return per_scene + [study_path("tables/planning.csv")]


def grains_targets():
    """grains.nc and the correlation of every grain scene, and the independence tables and figures,
    for rule all."""
    per_scene = [
        study_path(f"{scene}/{name}")
        for scene in GRAIN_SCENES
        for name in (
            "grains.nc",
            "correlation.json",
            "tables/correlogram.csv",
            "bands.nc",
            "band_tests.json",
            "tables/band_tests.csv",
            "figures/band_ccdf.png",
        )
    ]
    return (
        per_scene
        + [study_path(f"tables/{name}.csv") for name in INDEPENDENCE_TABLES]
        + [study_path("independence.json"), study_path("figures/correlation.png"), study_path("figures/frame.png")]
        + ([study_path("tables/band_planning.csv")] if GRAIN_SCENES else [])
    )


INDEPENDENCE_TABLES = ("correlation", "normal_shear", "frame", "packing_sample")


def stability_targets():
    """The stability table, for rule all, when the config says its scenes are the matrix."""
    return [study_path("tables/stability.csv")] if config.get("studies", {}).get("stability") else []


def knob_targets():
    """The knob study, for rule all, when the config asks for it (studies.knobs)."""
    return [study_path("tables/knobs.csv"), study_path("figures/knobs.png")] if knob_scenes() else []


def protocol_targets():
    if not protocol_scenes():
        return []
    return [study_path(f) for f in ("tables/protocols.csv", "tables/protocol_steps.csv", "figures/protocols.png")]


def vtk_states(scene):
    """The recorded states of a scene's run files, in time order: Case 2 also has the pre-load state."""
    return ["preload", "final"] if scene_case(scene) == 2 else ["final"]


def vtk_targets():
    """Every VTK file, for the workflow's target list: per chosen seed the .pvd of its states (which
    needs every state's .vtm)."""
    files = [study_path(f"{scene}/vtk/{seed}.pvd") for scene in config["scenes"] for seed in vtk_seeds(scene)]
    for scene in config["scenes"]:  # the snapshot runs' time series, one per stage
        for seed in snapshot_seeds(scene):
            files += [study_path(f"{scene}/vtk/{seed}_{stage}.pvd") for stage in snapshot_stages(scene)]
    return files
