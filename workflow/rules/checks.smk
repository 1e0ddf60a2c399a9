# Config checks, run when the workflow is read, before any job. Every block against its schema first
# (validation also fills the schemas' defaults, which every other file reads), then the values a
# schema accepts but that cannot describe a runnable study: each error names the key as the config
# file spells it (tests/test_config.py). The protocol study's check needs the deposition ids, so
# scenes.smk calls it once they are known.
import math
import re

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from granular.io.yade_modules import scene_module  # noqa: E402  (yade/*.py that need numpy only)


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
SOLID_FRACTION_FLOOR = 0.5  # a settled 2D disk packing is denser (≈ 0.8): H_max bounds any surface


def max_settled_height(sim):
    """Upper bound of the settled height: the scene's expected disk area (yade/disks.py) over L × 0.5."""
    return scene_module("disks").expected_disk_area(sim) / (sim["box_width"] * SOLID_FRACTION_FLOOR)


def check_case_matches_loading(scenes):
    """Case 2 is the footing case: its scene needs simulation.loading, and a Case 1 scene must not
    have one (else a `case: 2` scene would silently run as Case 1, or the reverse)."""
    for name, scene in scenes.items():
        has = "loading" in scene["simulation"]
        if scene["case"] == 2 and not has:
            raise WorkflowError(
                f"scenes.{name}.simulation.loading: missing; a case: 2 scene is the "
                "footing case and needs loading (friction_deg, footing_width, surface_load)"
            )
        if scene["case"] == 1 and has:
            raise WorkflowError(
                f"scenes.{name}.simulation.loading: a case: 1 scene has no footing; remove loading or set case: 2"
            )


def check_points_inside_packing(scenes):
    """Every control point (and its mirror) strictly inside the box and below the highest surface
    the N grains could make."""
    for name, scene in scenes.items():
        sim = scene["simulation"]
        half, top = sim["box_width"] / 2, max_settled_height(sim)
        for point, (x, h) in scene["measurement"]["points"].items():
            key = f"scenes.{name}.measurement.points.{point}"
            if not abs(x) < half:
                raise WorkflowError(
                    f"{key}: x = {x} m is outside the box (side walls at ±{half:g} m, simulation.box_width)"
                )
            if not h > 0:
                raise WorkflowError(f"{key}: h = {h} m is not above the floor (h = 0)")
            if not h < top:
                raise WorkflowError(
                    f"{key}: h = {h} m is above any possible surface: {sim['n_particles']} grains of "
                    f"D = {sim['mean_diameter']:g} m in a box {sim['box_width']:g} m wide settle below "
                    f"{top:.4g} m even at solid fraction {SOLID_FRACTION_FLOOR}"
                )


def check_control_volume_fits_packing(scenes):
    """The control volume V^c (m²) is a square of side √V^c around each point: it must fit across the
    box (side < box_width) and below the highest surface the grains could make (side < max_settled_height),
    else Σ^c = σ^m V^c describes a region larger than the packing (a value in the wrong unit, e.g.)."""
    for name, scene in scenes.items():
        sim, vc = scene["simulation"], scene["measurement"]["control_volume"]
        side, width, top = math.sqrt(vc), sim["box_width"], max_settled_height(sim)
        key = f"scenes.{name}.measurement.control_volume"
        if not side < width:
            raise WorkflowError(
                f"{key}: {vc:g} m² is a square of side {side:.4g} m, not narrower than the box "
                f"(simulation.box_width = {width:g} m)"
            )
        if not side < top:
            raise WorkflowError(
                f"{key}: {vc:g} m² is a square of side {side:.4g} m, taller than any possible packing: "
                f"{sim['n_particles']} grains of D = {sim['mean_diameter']:g} m in a box {width:g} m wide "
                f"settle below {top:.4g} m even at solid fraction {SOLID_FRACTION_FLOOR}"
            )


def check_footing_fits_box(scenes):
    for name, scene in scenes.items():
        loading = scene["simulation"].get("loading")
        if loading and not loading["footing_width"] < scene["simulation"]["box_width"]:
            raise WorkflowError(
                f"scenes.{name}.simulation.loading.footing_width: {loading['footing_width']} m is not "
                f"narrower than the box (simulation.box_width = {scene['simulation']['box_width']} m)"
            )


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


check_case_matches_loading(config["scenes"])
check_targets(config)
check_footing_fits_box(config["scenes"])
check_points_inside_packing(config["scenes"])
check_control_volume_fits_packing(config["scenes"])
check_named_references(config)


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
