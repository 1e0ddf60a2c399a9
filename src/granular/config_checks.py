"""Values the schemas accept but that cannot describe a runnable study, checked on the validated
config (granular.config_validation) when the workflow is read, before any job: each scene's own
cross-field checks (granular.scene.check_scene), a rough floor the grains could fall through, a
time step so small that a stage's cap is more steps than any job finishes, targets, names that point
at other parts of the config, snapshot stages, the knob study and the protocol study. Each error is
a ConfigError naming the key as the config file spells it (tests/test_config.py,
tests/test_config_checks.py); workflow/rules/checks.smk hands it to Snakemake."""

import math

import numpy as np

from granular.checkout import yade_module
from granular.config_validation import ConfigError
from granular.scene import SOLID_FRACTION_FLOOR, SceneConfigError, check_scene

# A stiffness (or density, or grain size) whose time step is so small that a stage's cap on its
# simulated time (max_time) is more steps than any job finishes: such a run would step until its
# job's time limit killed it (Young's modulus 1e300: dt ~ 1e-152 s). The study's deposition cap is
# ~280 000 steps; 1e9 steps of even a 200-grain scene take ~12 h at the fastest rate seen here
# (4.5e6 particle-steps/s).
MAX_PLANNED_STEPS = 1e9


def check_config(cfg):
    """Every check below that needs only the validated config (the protocol study's needs the
    deposition ids too: check_protocol_study)."""
    check_scenes(cfg["scenes"])
    check_steps_can_finish(cfg["scenes"])
    check_targets(cfg)
    check_named_references(cfg)
    check_snapshots(cfg["scenes"])
    check_knob_study(cfg)


def max_settled_height(sim):
    """Upper bound of the settled height: the scene's expected disk area (yade/disks.py) over L × the
    solid-fraction floor (granular.scene.SOLID_FRACTION_FLOOR)."""
    return yade_module("disks").expected_disk_area(sim) / (sim["box_width"] * SOLID_FRACTION_FLOOR)


def check_scenes(scenes):
    """Each scene's own cross-field checks (granular.scene.check_scene: case and loading, the footing
    inside the box, the control points and the control volume inside the packing), and its floor."""
    for name, scene in scenes.items():
        try:
            check_scene(name, scene, max_settled_height(scene["simulation"]))
        except SceneConfigError as err:
            raise ConfigError(str(err)) from None
        sim = scene["simulation"]
        bad = yade_module("box_floor").problems(
            sim.get("floor"), sim["diameter_spread"], f"scenes.{name}.simulation.floor"
        )
        if bad:
            raise ConfigError("\n".join(bad))


def check_named_references(cfg):
    """Names that point at other parts of the config: the packing sample's control point and the
    application's scene and point."""
    for name, scene in cfg["scenes"].items():
        sample = scene["measurement"].get("packing_sample")
        if sample and sample["point"] not in scene["measurement"]["points"]:
            raise ConfigError(
                f"scenes.{name}.measurement.packing_sample.point: {sample['point']!r} is not a control "
                f"point of scene {name!r} (measurement.points: {', '.join(scene['measurement']['points'])})"
            )
    app = cfg["analysis"]["application"]  # filled with the schema's defaults by the validation
    scene = app["scene"]
    if scene not in cfg["scenes"]:
        raise ConfigError(
            f"analysis.application.scene: {scene!r} is not a scene of this config (scenes: {', '.join(cfg['scenes'])})"
        )
    point = app["point"]
    if point not in cfg["scenes"][scene]["measurement"]["points"]:
        raise ConfigError(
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
                raise ConfigError(
                    f"{key}.points: {point!r} is not a control point of scene {name!r} "
                    f"(measurement.points: {', '.join(points)})"
                )
        if target["max_count"] < scene["seeds"]["count"]:
            raise ConfigError(
                f"{key}.max_count: {target['max_count']} is below the first batch "
                f"(seeds.count = {scene['seeds']['count']})"
            )
        studies = cfg.get("studies", {})
        if studies.get("stability") or name in studies.get("knobs", {}).get("scenes", []):
            raise ConfigError(f"{key}: the stability matrix and the knob study run fixed ensembles; remove the target")


def check_snapshots(scenes):
    """Snapshot stages a scene has: a Case 1 scene has no footing, and a Case 2 scene's deposition
    runs in the deposit job that the scenes of one deposition share (yade/snapshots.py)."""
    for name, scene in scenes.items():
        block = scene.get("snapshots", {})
        if scene["case"] == 1 and "footing" in block:
            raise ConfigError(f"scenes.{name}.snapshots.footing: a Case 1 scene has no footing stage")
        if scene["case"] == 2 and "deposition" in block:
            raise ConfigError(
                f"scenes.{name}.snapshots.deposition: not for a Case 2 scene, whose deposition is a job "
                "shared by the scenes of one deposition; snapshots.footing takes the footing's frames"
            )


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
                raise ConfigError(
                    f"scenes.{name}.simulation.young_modulus: {sim['young_modulus']:g} Pa gives a time step of "
                    f"~{dt:.3g} s (with density {sim['density']:g}, mean_diameter {sim['mean_diameter']:g}), so "
                    f"the cap simulation.{stage}.max_time = {cap:g} s is ~{steps:.3g} estimated steps, more than "
                    f"{MAX_PLANNED_STEPS:.0e} a job can finish: the run would step until its time limit"
                )


def check_knob_study(cfg):
    """The knob study's scenes exist and include its default."""
    knobs = cfg.get("studies", {}).get("knobs")
    if not knobs:
        return
    for name in knobs["scenes"]:
        if name not in cfg["scenes"]:
            raise ConfigError(
                f"studies.knobs.scenes: {name!r} is not a scene of this config (scenes: {', '.join(cfg['scenes'])})"
            )
    if knobs["default"] not in knobs["scenes"]:
        raise ConfigError(f"studies.knobs.default: {knobs['default']!r} is not one of studies.knobs.scenes")


def check_protocol_study(cfg, names, deposition):
    """Every scene of studies.protocols (`names`) exists, is Case 2, shares the first one's deposition
    and seeds; deposition(name) is the scene's deposition id, None for a scene without a footing
    (workflow/rules/scenes.smk, scene_deposition)."""
    if not names:
        return
    for name in names:
        if name not in cfg["scenes"]:
            raise ConfigError(
                f"studies.protocols.scenes: {name!r} is not a scene of this config (scenes: {', '.join(cfg['scenes'])})"
            )
        if deposition(name) is None:
            raise ConfigError(f"studies.protocols.scenes: {name!r} has no footing (simulation.loading): not Case 2")
    first = names[0]
    for name in names[1:]:
        if deposition(name) != deposition(first):
            raise ConfigError(
                f"studies.protocols.scenes: {name!r} and {first!r} do not share a deposition (their simulation "
                "blocks differ outside the footing's loading keys), so their packings are not the same"
            )
        if cfg["scenes"][name]["seeds"] != cfg["scenes"][first]["seeds"]:
            raise ConfigError(f"studies.protocols.scenes: {name!r} has other seeds than {first!r}")
