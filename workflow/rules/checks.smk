# Config checks, run when the workflow is read, before any job. Every block against its schema first
# (validation also fills the schemas' defaults, which every other file reads), then the values a
# schema accepts but that cannot describe a runnable study: each error names the key as the config
# file spells it (tests/test_config.py). The protocol study's check needs the deposition ids, so
# scenes.smk calls it once they are known.
import math
import re

import numpy as np

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from granular.config_files import SceneBlockError, expand_scenes  # noqa: E402
from granular.checkout import yade_module  # noqa: E402  (yade/*.py that need numpy only)
from granular.scene import SOLID_FRACTION_FLOOR, SceneConfigError, check_scene  # noqa: E402


def validate_naming_the_key(data, schema):
    """snakemake.utils.validate, with the first line of its error naming the key as the config file
    spells it (scenes.case1.target.relative_se: …); the schema's full message follows."""
    try:
        validate(data, schema)
    except WorkflowError as err:
        where = re.search(r"^On instance((?:\[[^\]]+\])+):", str(err), re.M)
        if where is None:
            raise
        key = ".".join(part.strip("'\"") for part in re.findall(r"\[([^\]]+)\]", where.group(1)))
        problem = re.search(r"^ValidationError: (.*)$", str(err), re.M)
        raise WorkflowError(
            f"Error validating config file: {key}: {problem.group(1) if problem else 'invalid'}\n{err}"
        ) from None


# Keys that moved: name the new place before the schema's generic "additional property" error.
MOVED_KEYS = {
    "stability_matrix": "studies.stability (true)",
    "protocol_study": "studies.protocols (with the same scenes list)",
}
for old_key, new_key in MOVED_KEYS.items():
    if old_key in config:
        raise WorkflowError(f"{old_key}: moved to {new_key}; the study roles are all under `studies:`")


def check_finite_numbers(cfg):
    """No .nan, .inf or -.inf anywhere in the config (every block, the anchors' blocks, list items
    such as a point's coordinates): YAML reads them as floats, NaN passes every bound of a schema
    (each comparison is false) and .inf every lower one, so neither the schemas nor the cross-field
    checks below would name them. The YADE side refuses them in a scene.json the same way
    (yade/scene_config.py, whose walk this is)."""
    scene_config = yade_module("scene_config")
    bad = [scene_config.not_finite(key, value) for key, value in scene_config.non_finite_numbers(cfg)]
    if bad:
        raise WorkflowError("Error validating config file: " + "\n".join(bad))


# A scene `from:` one of the study's (config/shared/study_scenes.yaml) is its block with the scene's own
# changes merged in (granular.config_files); everything below sees the expanded scenes only.
try:
    _expanded = expand_scenes(config)
except SceneBlockError as err:
    raise WorkflowError(f"Error validating config file: {err}") from None
config.clear()
config.update(_expanded)

check_finite_numbers(config)

# The whole config first (errors name the full key path), then each block against its own schema:
# snakemake's validate fills `default:` values only through direct properties, not through $ref.
validate_naming_the_key(config, "../schemas/config.schema.yaml")

# A scene's `simulation:` block is its physics and the run's identity: it is written to scene.json,
# which every simulate job reads and whose hash each run file records (config_hash). Print settings
# are not part of it: they live under `yade:` and reach YADE outside the scene config, so changing
# one reruns nothing. simulation.schema.yaml still gives YADE a default for these keys (YADE fills
# it for a scene config without them); the workflow removes that default again below.
PRINT_SETTINGS = ("progress_interval_s",)


def check_no_print_settings_in_scenes(scenes):
    for name, scene in scenes.items():
        for key in PRINT_SETTINGS:
            if key in scene["simulation"]:
                raise WorkflowError(
                    f"scenes.{name}.simulation.{key}: a print setting, not part of the scene (it would "
                    f"make every packing rerun when changed); set yade.{key} instead"
                )


check_no_print_settings_in_scenes(config["scenes"])
for _scene in config["scenes"].values():
    validate(_scene["simulation"], "../schemas/simulation.schema.yaml")
    validate(_scene["measurement"], "../schemas/measurement.schema.yaml")
    for _key in PRINT_SETTINGS:
        _scene["simulation"].pop(_key, None)
    if "target" in _scene:
        validate(_scene["target"], "../schemas/target.schema.yaml")
validate(config.setdefault("analysis", {}), "../schemas/analysis.schema.yaml")

SCENES = list(config["scenes"])
STUDY = config["study"]


# Values the schema accepts but that cannot describe a runnable study: each check names the key and
# stops the run before any job (tests/test_config.py).
def max_settled_height(sim):
    """Upper bound of the settled height: the scene's expected disk area (yade/disks.py) over L × the
    solid-fraction floor (granular.scene.SOLID_FRACTION_FLOOR)."""
    return yade_module("disks").expected_disk_area(sim) / (sim["box_width"] * SOLID_FRACTION_FLOOR)


def check_scenes(scenes):
    """Each scene's own cross-field checks (granular.scene.check_scene: case and loading, the footing
    inside the box, the control points and the control volume inside the packing)."""
    for name, scene in scenes.items():
        try:
            check_scene(name, scene, max_settled_height(scene["simulation"]))
        except SceneConfigError as err:
            raise WorkflowError(str(err)) from None
        sim = scene["simulation"]
        bad = yade_module("box_floor").problems(
            sim.get("floor"), sim["diameter_spread"], f"scenes.{name}.simulation.floor"
        )
        if bad:
            raise WorkflowError("\n".join(bad))


def check_named_references(cfg):
    """Names that point at other parts of the config: the packing sample's control point and the
    application's scene and point."""
    for name, scene in cfg["scenes"].items():
        sample = scene["measurement"].get("packing_sample")
        if sample and sample["point"] not in scene["measurement"]["points"]:
            raise WorkflowError(
                f"scenes.{name}.measurement.packing_sample.point: {sample['point']!r} is not a control "
                f"point of scene {name!r} (measurement.points: {', '.join(scene['measurement']['points'])})"
            )
    app = cfg["analysis"]["application"]  # filled with the schema's defaults by validate
    scene = app["scene"]
    if scene not in cfg["scenes"]:
        raise WorkflowError(
            f"analysis.application.scene: {scene!r} is not a scene of this config "
            f"(scenes: {', '.join(cfg['scenes'])})"
        )
    point = app["point"]
    if point not in cfg["scenes"][scene]["measurement"]["points"]:
        raise WorkflowError(
            f"analysis.application.point: {point!r} is not a control point of scene "
            f"{scene!r} (measurement.points: "
            f"{', '.join(cfg['scenes'][scene]['measurement']['points'])})"
        )


def check_targets(cfg):
    """A target's points are the scene's control points, its max_count holds the first batch, and
    the stability matrix and the knob study (whose rules list every seed when the workflow is read,
    workflow/rules/analyse.smk) have fixed ensembles."""
    for name, scene in cfg["scenes"].items():
        target = scene.get("target")
        if target is None:
            continue
        key = f"scenes.{name}.target"
        points = scene["measurement"]["points"]
        for point in target.get("points", []):
            if point not in points:
                raise WorkflowError(
                    f"{key}.points: {point!r} is not a control point of scene {name!r} "
                    f"(measurement.points: {', '.join(points)})"
                )
        if target["max_count"] < scene["seeds"]["count"]:
            raise WorkflowError(
                f"{key}.max_count: {target['max_count']} is below the first batch "
                f"(seeds.count = {scene['seeds']['count']})"
            )
        studies = cfg.get("studies", {})
        if studies.get("stability") or name in studies.get("knobs", {}).get("scenes", []):
            raise WorkflowError(
                f"{key}: the stability matrix and the knob study run fixed ensembles; remove the target"
            )


def check_snapshots(scenes):
    """Snapshot stages a scene has: a Case 1 scene has no footing, and a Case 2 scene's deposition
    runs in the deposit job that the scenes of one deposition share (yade/snapshots.py)."""
    for name, scene in scenes.items():
        block = scene.get("snapshots", {})
        if scene["case"] == 1 and "footing" in block:
            raise WorkflowError(f"scenes.{name}.snapshots.footing: a Case 1 scene has no footing stage")
        if scene["case"] == 2 and "deposition" in block:
            raise WorkflowError(
                f"scenes.{name}.snapshots.deposition: not for a Case 2 scene, whose deposition is a job "
                "shared by the scenes of one deposition; snapshots.footing takes the footing's frames"
            )


# A stiffness (or density, or grain size) whose time step is so small that a stage's cap on its
# simulated time (max_time) is more steps than any job finishes: such a run would step until its
# job's time limit killed it (Young's modulus 1e300: dt ~ 1e-152 s). The study's deposition cap is
# ~280 000 steps; 1e9 steps of even a 200-grain scene take ~12 h at the fastest rate seen here
# (4.5e6 particle-steps/s).
MAX_PLANNED_STEPS = 1e9


def check_steps_can_finish(scenes):
    """dt from the scene's own formula (yade/disks.time_step, safety mode, at the extreme radii; the
    pwave mode gives the same order), and each stage cap's steps, max_time / dt."""
    disks = yade_module("disks")
    for name, scene in scenes.items():
        sim = scene["simulation"]
        half, spread = sim["mean_diameter"] / 2, sim["diameter_spread"]
        radii = np.array([half * (1 - spread), half * (1 + spread)])
        safety = dict(sim, time_step=dict(sim["time_step"], mode="safety"))
        with np.errstate(all="ignore"):
            dt = disks.time_step(safety, radii)
        stages = [("deposition", sim["deposition"]["max_time"])]
        if "loading" in sim:
            stages.append(("loading", sim["loading"]["max_time"]))
        for stage, cap in stages:
            steps = cap / dt if dt > 0 and math.isfinite(dt) else math.inf
            if not steps <= MAX_PLANNED_STEPS:
                raise WorkflowError(
                    f"scenes.{name}.simulation.young_modulus: {sim['young_modulus']:g} Pa gives a time step of "
                    f"~{dt:.3g} s (with density {sim['density']:g}, mean_diameter {sim['mean_diameter']:g}), so "
                    f"the cap simulation.{stage}.max_time = {cap:g} s is ~{steps:.3g} estimated steps, more than "
                    f"{MAX_PLANNED_STEPS:.0e} a job can finish: the run would step until its time limit"
                )


check_scenes(config["scenes"])
check_steps_can_finish(config["scenes"])
check_targets(config)
check_named_references(config)
check_snapshots(config["scenes"])


def check_knob_study(cfg):
    """The knob study's scenes exist and include its default."""
    knobs = cfg.get("studies", {}).get("knobs")
    if not knobs:
        return
    for name in knobs["scenes"]:
        if name not in cfg["scenes"]:
            raise WorkflowError(
                f"studies.knobs.scenes: {name!r} is not a scene of this config (scenes: {', '.join(cfg['scenes'])})"
            )
    if knobs["default"] not in knobs["scenes"]:
        raise WorkflowError(f"studies.knobs.default: {knobs['default']!r} is not one of studies.knobs.scenes")


check_knob_study(config)


# Called in scenes.smk, after the deposition ids (scene_deposition).
def check_protocol_study():
    """Every scene of studies.protocols exists, is Case 2, shares the first one's deposition and seeds."""
    names = protocol_scenes()
    if not names:
        return
    for name in names:
        if name not in config["scenes"]:
            raise WorkflowError(
                f"studies.protocols.scenes: {name!r} is not a scene of this config (scenes: {', '.join(SCENES)})"
            )
        if scene_deposition(name) is None:
            raise WorkflowError(f"studies.protocols.scenes: {name!r} has no footing (simulation.loading): not Case 2")
    first = names[0]
    for name in names[1:]:
        if scene_deposition(name) != scene_deposition(first):
            raise WorkflowError(
                f"studies.protocols.scenes: {name!r} and {first!r} do not share a deposition (their simulation "
                "blocks differ outside the footing's loading keys), so their packings are not the same"
            )
        if scene_config(name)["seeds"] != scene_config(first)["seeds"]:
            raise WorkflowError(f"studies.protocols.scenes: {name!r} has other seeds than {first!r}")
