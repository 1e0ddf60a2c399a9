# A scene's config blocks and the keys of them each rule is given as params (a job reruns when its
# params change, so each gets only the keys it reads); the depositions that Case 2 scenes share; the
# scenes of the grain, knob and protocol studies.
import math

from granular.checkout import yade_module  # noqa: E402  (yade/*.py that need numpy only)


def scene_config(scene):
    return config["scenes"][scene]


def scene_case(scene):
    return scene_config(scene)["case"]


def scene_simulation(scene):
    """The scene's physics: what scene.json holds (and config_hash covers), without `name`."""
    return scene_config(scene)["simulation"]


def scene_measurement(scene):
    return scene_config(scene)["measurement"]


def simulate_resource(scene, name):
    """A YADE job's runtime_minutes or mem_mb: the scene's own value, else the yade: default."""
    return scene_config(scene).get(name, config["yade"][name])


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


def case_category(wildcards):
    return f"Case {scene_case(wildcards.scene)}"


# The depositions. A Case 2 scene runs in two jobs that meet at the deposited packing
# (yade/deposit.py): `deposit` (one per deposition and seed) and `simulate` (its footing stages).
# Scenes whose deposition identity is the same (yade/scene_config.deposition_identity: every
# simulation key but the footing stage's) share the deposit, so protocols are compared on identical
# packings and the deposition is paid once per seed.
def deposition_id(simulation):
    """The deposit folder's name: the first 16 hex digits of the deposition identity's hash."""
    identity = yade_module("scene_config").deposition_identity(simulation)
    return yade_module("runfile").config_hash(identity)[:16]


DEPOSITIONS = {
    deposition_id(scene_simulation(scene)): yade_module("scene_config").deposition_identity(scene_simulation(scene))
    for scene in SCENES
    if "loading" in scene_simulation(scene)
}


def scene_deposition(scene):
    """The scene's deposition id, or None (Case 1: one job does it all)."""
    sim = scene_simulation(scene)
    return deposition_id(sim) if "loading" in sim else None


def deposition_resource(deposition, name):
    """A deposit's limits: the largest of the scenes that share it."""
    users = [s for s in SCENES if scene_deposition(s) == deposition]
    return max(simulate_resource(s, name) for s in users)


# The Case 2 protocol study (config key studies.protocols): scenes that share one deposition.
def protocol_scenes():
    return config.get("studies", {}).get("protocols", {}).get("scenes", [])


check_protocol_study()  # (checks.smk) now that the scenes' depositions are known


# The grain study: the scenes that write grains.nc, and the time limit of their gather.
def scene_grains(scene):
    """Whether the scene writes grains.nc (gather.grains, default true) and so gets its correlation."""
    return scene_config(scene).get("gather", {}).get("grains", True)


GRAIN_SCENES = [scene for scene in SCENES if scene_grains(scene)]


def grains_runtime(wildcards):
    """Minutes for gather_grains: ~1 s of Voronoi cells per 5000 grains here (2.1 s for 15 000),
    twice that, and half an hour to spare."""
    sim = scene_simulation(wildcards.scene)
    grains = sim["n_particles"] * seed_count_bound(wildcards.scene)  # an adaptive scene: its max_count
    return 30 + math.ceil(2 * grains / 5000 / 60)


# The knob study's scenes (config key studies.knobs); the stability table reads every scene.
def knob_scenes():
    return config.get("studies", {}).get("knobs", {}).get("scenes", [])


def knob_default_scene():
    return config.get("studies", {}).get("knobs", {}).get("default")


def stability_keys(scene):
    """What the stability table reads of a scene: its case, its expected verdict and its physics."""
    cfg = scene_config(scene)
    return {key: cfg[key] for key in ("case", "expect", "simulation") if key in cfg}
