# Helpers of workflow/rules/grains.smk: which scenes write grains.nc, its inputs and runtime, the targets
# for rule all.


def scene_grains(scene):
    """Whether the scene writes grains.nc (gather.grains, default true) and so gets its correlation."""
    return scene_config(scene).get("gather", {}).get("grains", True)


GRAIN_SCENES = [scene for scene in SCENES if scene_grains(scene)]


def scene_runs(wildcards):
    return [run_file(wildcards.scene, seed) for seed in scene_seeds(wildcards.scene)]


def grains_runtime(wildcards):
    """Minutes for gather_grains: ~1 s of Voronoi cells per 5000 grains here (2.1 s for 15 000),
    twice that, and half an hour to spare."""
    sim = scene_simulation(wildcards.scene)
    grains = sim["n_particles"] * seed_count_bound(wildcards.scene)  # an adaptive scene: its max_count
    return 30 + math.ceil(2 * grains / 5000 / 60)


def grains_targets():
    """Every output of this file, for rule all."""
    per_scene = [
        study_path(f"{scene}/{name}")
        for scene in GRAIN_SCENES
        for name in ("grains.nc", "correlation.json", "tables/correlogram.csv")
    ]
    return (
        per_scene
        + [study_path(f"tables/{name}.csv") for name in INDEPENDENCE_TABLES]
        + [study_path("independence.json"), study_path("figures/correlation.png"), study_path("figures/frame.png")]
    )


INDEPENDENCE_TABLES = ("correlation", "normal_shear", "frame", "packing_sample")
