"""What a scene is: its case, box and grain constants, control points and, in Case 2, the footing and
its protocol. Built once from the scene's validated config (Scene.from_config), written into every
dataset of the scene as one attribute (ATTRIBUTE, JSON) and read back by one accessor
(Scene.of_dataset): every "is this Case 2, what is its load, what force does the footing aim at"
question of the analysis goes through it; so do a scene's control points and their mirrors
(control_points), the pooling of a point with its mirror (pooled_with_mirror) and the load level of
its tests (Scene.load_level). What the footing's keys mean where YADE reads them too (the target
force 2a·p, whether the footing is pushed until that force) is written once, in the YADE side's
config module yade/scene_config.py, and read here through granular.checkout. Numpy and the
standard library only (a low layer of the package, above the door to the checkout)."""

import functools
import json
import math
from dataclasses import asdict, dataclass

import numpy as np

from granular.checkout import SCHEMAS, yade_module  # the schemas: the one place the defaults are written

ATTRIBUTE = "scene_model"  # the datasets' global attribute holding Scene.to_json() ("scene" is its name)


@functools.cache
def schema_defaults(schema, block):
    """The defaults of one block of workflow/schemas/<schema>.schema.yaml (a top-level key)."""
    import yaml  # the schema's own format

    props = yaml.safe_load((SCHEMAS / f"{schema}.schema.yaml").read_text())["properties"][block]["properties"]
    return {key: spec["default"] for key, spec in props.items() if "default" in spec}


def loading_defaults():
    """The `loading` block's defaults, from workflow/schemas/simulation.schema.yaml."""
    return schema_defaults("simulation", "loading")


def correlation_defaults():
    """The analysis' `correlation` block's defaults, from workflow/schemas/analysis.schema.yaml."""
    return schema_defaults("analysis", "correlation")


# ---------------------------------------------------------------------------------------------- #
# How the measured samples are named: a configured control point P, its mirror at −x ("P_m", the
# extract's and dataset's `point` coordinate), the pooled sample of P and its reflected mirror
# ("P+P_m", analysis.json) and the packing sample at P ("P_packing"). The one place these are
# spelled; every module asks here.
# ---------------------------------------------------------------------------------------------- #
MIRROR_SUFFIX, POOL_JOIN, PACKING_SAMPLE_SUFFIX = "_m", "+", "_packing"
SURFACE = "surface"  # the load level of a scene without footing: its free surface (physics.continuum.LOAD_LEVELS)


def mirror_name(point):
    """The name of point's mirror (x → −x)."""
    return f"{point}{MIRROR_SUFFIX}"


def is_mirror(name):
    return name.endswith(MIRROR_SUFFIX) and not is_pooled(name)


def unmirrored(name):
    """The configured point a point or mirror name belongs to."""
    return name.removesuffix(MIRROR_SUFFIX) if is_mirror(name) else name


def pooled_name(point):
    """The name of the sample pooling point with its reflected mirror."""
    return f"{point}{POOL_JOIN}{mirror_name(point)}"


def is_pooled(name):
    return POOL_JOIN in name


def packing_sample_name(point):
    """The name of the packing sample taken at point."""
    return f"{point}{PACKING_SAMPLE_SUFFIX}"


def is_packing_sample(name):
    return name.endswith(PACKING_SAMPLE_SUFFIX)


def base_point(name):
    """The configured point any sample name is taken at (P for P, P_m, P+P_m and P_packing)."""
    if is_pooled(name):
        return name.split(POOL_JOIN)[0]
    return unmirrored(name.removesuffix(PACKING_SAMPLE_SUFFIX) if is_packing_sample(name) else name)


def control_points(measurement):
    """[(name, x, h, mirror_sign)] of a `measurement` block (its `points` and `mirror`): the configured
    points, then their mirrors (x → −x, x ≠ 0), the order of the extract's and the dataset's points."""
    points = [(name, float(x), float(h), 1) for name, (x, h) in measurement["points"].items()]
    if measurement.get("mirror", False):
        points += [(mirror_name(name), -x, h, -1) for name, x, h, _ in points if x != 0.0]
    return points


def reflected(T):
    """A tensor (..., 2, 2) reflected x → −x: σ_xz and σ_zx change sign. A sample at a mirror point,
    reflected, is a sample of the original point's continuum state (the continuum field of a load
    centred at x = 0 is symmetric in σ_xx, σ_zz and antisymmetric in σ_xz)."""
    out = np.array(T, float, copy=True)
    out[..., 0, 1] *= -1.0
    out[..., 1, 0] *= -1.0
    return out


def pooled_with_mirror(point, tensors):
    """The value at a configured point pooled with its mirror's, packing by packing: the mean of the
    point's tensor and its mirror's reflected, entry by entry over the finite ones (NaN where neither
    is); the point's own where tensors (name → array (..., 2, 2)) has no mirror of it. One value per
    packing, so that a standard error over packings accounts for the two cells' correlation."""
    own = np.asarray(tensors[point], float)
    if mirror_name(point) not in tensors:
        return own
    cells = np.stack([own, reflected(tensors[mirror_name(point)])])
    finite = np.isfinite(cells)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(finite, cells, 0.0).sum(axis=0) / finite.sum(axis=0)


def yade_config():
    """yade/scene_config.py: what the footing's keys mean, written once for YADE and the package."""
    return yade_module("scene_config")


def until_force(approach):
    """Whether a `loading.approach` pushes the footing at push_speed until its first reach of 2a·p."""
    return yade_config().until_force(approach)


def stops_at_first_reach(approach, after_first_reach):
    """The stop rule of a footing protocol (as a scene's Footing, or a table row, spells it): pushed
    until the first reach of 2a·p and stopped there, the state measured at that step."""
    return until_force(approach) and after_first_reach == "stop"


@dataclass(frozen=True)
class Footing:
    """The rigid strip footing of Case 2 and how it is brought to its load."""

    width: float  # 2a, m
    surface_load: float  # p, Pa
    friction_deg: float  # φ₁, the contacts' friction once the footing loads the packing
    approach: str  # "until_force" (pushed until the first reach), "push" (held at 2a·p until rest) or "load"
    push_speed: float | None = None  # m/s, until_force only
    after_first_reach: str | None = None  # "stop", "rest" or "hold", until_force only

    @property
    def half_width(self):
        """a, m."""
        return 0.5 * self.width

    @property
    def target_force(self):
        """2a·p, the vertical force (N/m) the footing is brought to (yade/scene_config.py's)."""
        return yade_config().target_force(self.width, self.surface_load)

    @property
    def until_force(self):
        """Whether the footing is pushed at push_speed until its first reach of 2a·p (approach
        until_force); after_first_reach says what follows."""
        return until_force(self.approach)

    @property
    def stops_at_first_reach(self):
        """Whether the state measured is the one at the first reach of 2a·p (until_force, stop)."""
        return stops_at_first_reach(self.approach, self.after_first_reach)

    @classmethod
    def from_loading(cls, loading):
        """From a `loading` block; a key it leaves out takes the schema's default."""
        loading = {**loading_defaults(), **loading}
        stopped = until_force(loading["approach"])
        return cls(
            width=float(loading["footing_width"]),
            surface_load=float(loading["surface_load"]),
            friction_deg=float(loading["friction_deg"]),
            approach=loading["approach"],
            push_speed=float(loading["push_speed"]) if stopped else None,
            after_first_reach=loading["after_first_reach"] if stopped else None,
        )


@dataclass(frozen=True)
class Scene:
    """One scene of a study (its `scenes.<name>` block, validated)."""

    name: str
    case: int  # 1: own weight; 2: own weight + rigid strip footing
    box_width: float  # L, m
    mean_diameter: float  # D, m
    density: float  # ρ_s, kg/m³
    gravity: float  # g, m/s²
    control_volume: float  # V^c, m²
    points: dict  # control point name -> (x, h), m
    mirror: bool = False  # each point off the axis also measured at −x
    footing: Footing | None = None
    floor: str = "flat"  # "flat" (the wall) or "rough" (a row of fixed disks: boundary, not grains)

    @property
    def rough_floor(self):
        """Whether the floor is a row of fixed disks (their contacts are the floor's, not grains')."""
        return self.floor == "rough"

    @property
    def loaded(self):
        """Whether a footing loads the packing (Case 2)."""
        return self.footing is not None

    def control_points(self):
        """[(name, x, h, mirror_sign)]: the points, then their mirrors (control_points)."""
        return control_points({"points": self.points, "mirror": self.mirror})

    def load_level(self, configured):
        """Where the continuum's strip load sits for the tests: the analysis' `load_level` (its
        schema's default when a config leaves it out) under a footing; without one, the free surface."""
        return configured if self.loaded else SURFACE

    @classmethod
    def from_config(cls, name, case, simulation, measurement):
        loading = simulation.get("loading")
        return cls(
            name=name,
            case=int(case),
            box_width=float(simulation["box_width"]),
            mean_diameter=float(simulation["mean_diameter"]),
            density=float(simulation["density"]),
            gravity=float(simulation["gravity"]),
            control_volume=float(measurement["control_volume"]),
            points={p: tuple(float(v) for v in xy) for p, xy in measurement["points"].items()},
            mirror=bool(measurement.get("mirror", False)),
            footing=Footing.from_loading(loading) if loading else None,
            floor=(simulation.get("floor") or {}).get("kind", "flat"),
        )

    def to_json(self):
        return json.dumps(asdict(self), sort_keys=True)

    @classmethod
    def from_json(cls, text):
        fields = json.loads(text)
        footing = fields.pop("footing")
        fields["points"] = {p: tuple(xy) for p, xy in fields["points"].items()}
        return cls(**fields, footing=Footing(**footing) if footing else None)

    @classmethod
    def of_dataset(cls, ds):
        """The scene of a dataset (ensemble.nc, grains.nc, or anything with their attributes). A dataset
        written before the attribute existed gets it from the configs it records."""
        attrs = ds.attrs
        if ATTRIBUTE in attrs:
            return cls.from_json(attrs[ATTRIBUTE])
        return cls.from_config(
            str(attrs.get("scene", "")),
            attrs["case"],
            json.loads(attrs["simulation_config"]),
            json.loads(attrs["measurement_config"]),
        )


# ---------------------------------------------------------------------------------------------- #
# A scene config's cross-field checks: values each schema accepts but that cannot describe a
# runnable scene. Each error names the key as the config file spells it (scenes.<name>.…); the
# workflow runs them before any job (granular.config_checks, from workflow/rules/checks.smk), tests/test_scene_model.py directly.
# ---------------------------------------------------------------------------------------------- #
SOLID_FRACTION_FLOOR = 0.5  # a settled 2D disk packing is denser (≈ 0.8): H_max bounds any surface


class SceneConfigError(ValueError):
    """A scene config that passes its schema but cannot be run; the message names the key."""


def check_scene(name, scene, max_height):
    """Every cross-field check of one scene (its `scenes.<name>` block); max_height: an upper bound
    of its settled height (m), the grains' area over L × SOLID_FRACTION_FLOOR."""
    check_case_matches_loading(name, scene)
    check_footing_fits_box(name, scene)
    check_points_inside_packing(name, scene, max_height)
    check_control_volume_fits_packing(name, scene, max_height)


def check_case_matches_loading(name, scene):
    """Case 2 is the footing case: its scene needs simulation.loading, and a Case 1 scene must not
    have one (else a `case: 2` scene would silently run as Case 1, or the reverse)."""
    has = "loading" in scene["simulation"]
    if scene["case"] == 2 and not has:
        raise SceneConfigError(
            f"scenes.{name}.simulation.loading: missing; a case: 2 scene is the "
            "footing case and needs loading (friction_deg, footing_width, surface_load)"
        )
    if scene["case"] == 1 and has:
        raise SceneConfigError(
            f"scenes.{name}.simulation.loading: a case: 1 scene has no footing; remove loading or set case: 2"
        )


def check_points_inside_packing(name, scene, top):
    """Every control point (and its mirror) strictly inside the box and below the highest surface
    the N grains could make (top)."""
    sim = scene["simulation"]
    half = sim["box_width"] / 2
    for point, (x, h) in scene["measurement"]["points"].items():
        key = f"scenes.{name}.measurement.points.{point}"
        if not abs(x) < half:
            raise SceneConfigError(
                f"{key}: x = {x} m is outside the box (side walls at ±{half:g} m, simulation.box_width)"
            )
        if not h > 0:
            raise SceneConfigError(f"{key}: h = {h} m is not above the floor (h = 0)")
        if not h < top:
            raise SceneConfigError(
                f"{key}: h = {h} m is above any possible surface: {sim['n_particles']} grains of "
                f"D = {sim['mean_diameter']:g} m in a box {sim['box_width']:g} m wide settle below "
                f"{top:.4g} m even at solid fraction {SOLID_FRACTION_FLOOR}"
            )


def check_control_volume_fits_packing(name, scene, top):
    """The control volume V^c (m²) is a square of side √V^c around each point: it must fit across the
    box (side < box_width) and below the highest surface the grains could make (side < top), else
    Σ^c = σ^m V^c describes a region larger than the packing (a value in the wrong unit, e.g.)."""
    sim, vc = scene["simulation"], scene["measurement"]["control_volume"]
    side, width = math.sqrt(vc), sim["box_width"]
    key = f"scenes.{name}.measurement.control_volume"
    if not side < width:
        raise SceneConfigError(
            f"{key}: {vc:g} m² is a square of side {side:.4g} m, not narrower than the box "
            f"(simulation.box_width = {width:g} m)"
        )
    if not side < top:
        raise SceneConfigError(
            f"{key}: {vc:g} m² is a square of side {side:.4g} m, taller than any possible packing: "
            f"{sim['n_particles']} grains of D = {sim['mean_diameter']:g} m in a box {width:g} m wide "
            f"settle below {top:.4g} m even at solid fraction {SOLID_FRACTION_FLOOR}"
        )


def check_footing_fits_box(name, scene):
    loading = scene["simulation"].get("loading")
    if loading and not loading["footing_width"] < scene["simulation"]["box_width"]:
        raise SceneConfigError(
            f"scenes.{name}.simulation.loading.footing_width: {loading['footing_width']} m is not "
            f"narrower than the box (simulation.box_width = {scene['simulation']['box_width']} m)"
        )
