"""The small configs (smoke, adaptive, stability, knobs) start from the small scenes of
config/shared/small_scenes.yaml, which start from the study's. The tables below are what each
changes, after the schemas have filled their defaults: a reader sees here what a small config's
scene is, and a change to one, or to a base under it, shows as a failing row."""

import pytest
import yaml

from granular.config_files import library, load
from test_config_files import differences, flat
from workflow_util import REPO

BANDS = {"bin_height": 0.01, "floor_clearance": 0.02, "surface_clearance": 0.03, "wall_clearance": 0.02}
PROFILE = {f"measurement.profile.{k}": v for k, v in BANDS.items()}
# each small scene against the study's scene it starts from
BASES = {
    "small_case1": {
        "from": "case1",
        "changes": {"n_particles": 300, "box_width": 0.15, "measurement.points": {"O": [0.0, 0.06]}, **PROFILE},
    },
    "small_case2": {
        "from": "case2",
        "changes": {
            "n_particles": 300,
            "box_width": 0.2,
            "loading.surface_load": 5000.0,
            "loading.approach": "push",
            "loading.after_first_reach": "stop",  # the schema's default (the study's is hold), unread by a push
            "measurement.points": {"O": [0.0, 0.06], "A": [0.04, 0.06]},
            **PROFILE,
        },
    },
}
RESPONSE = {
    "measurement.response.slab_heights": [0.04, 0.08],
    "measurement.response.band_heights": [0.035, 0.085],
    "measurement.response.region_half_width": 0.06,
    "measurement.response.region_min_h": 0.04,
}
KNOB = {"n_particles": 500, "box_width": 0.2, "time_step.safety_factor": 0.5, "measurement.points": {"O": [0.0, 0.08]}}


def knob(**change):
    """A knob scene's changes: the knob default's, and the one knob it moves (dotted key)."""
    return {**KNOB, **{key.replace("__", "."): value for key, value in change.items()}}


# config → scene → (its base, {dotted key: value} where its filled blocks differ from the base's)
DIFFERENCES = {
    "smoke.yaml": {
        "case1": ("small_case1", {"n_particles": 200, "box_width": 0.12, **RESPONSE}),
        "case2": ("small_case2", RESPONSE),
        "packing": (
            "small_case1",
            {
                "n_particles": 400,
                "box_width": 0.3,
                "measurement.points": {"O": [0.0, 0.05]},
                "measurement.packing_sample.point": "O",
                "measurement.packing_sample.band_half_height": 0.005,
                "measurement.packing_sample.wall_clearance": 0.03,
                **RESPONSE,
            },
        ),
    },
    "adaptive.yaml": {
        "case1": ("small_case1", {"n_particles": 600, "box_width": 0.2, "measurement.points": {"O": [0.0, 0.1]}}),
        "case2": ("small_case2", {}),
    },
    "stability.yaml": {
        "baseline": ("small_case1", {}),
        "stiff_1e11": ("small_case1", {"young_modulus": 1.0e11}),
        "stiff_1e12": ("small_case1", {"young_modulus": 1.0e12}),
        "soft_1e8": ("small_case1", {"young_modulus": 1.0e8}),
        "frictionless": ("small_case1", {"deposition.friction_deg": 0.0}),
        "friction_45": ("small_case1", {"deposition.friction_deg": 45.0}),
        "monodisperse": ("small_case1", {"diameter_spread": 0.0}),
        "wide_spread": ("small_case1", {"diameter_spread": 0.3}),
        "footing_1p": ("small_case2", {}),
        "footing_2p": ("small_case2", {"loading.surface_load": 10000.0}),
        "footing_5p": ("small_case2", {"loading.surface_load": 25000.0}),
        "tiny_n30": (
            "small_case1",
            {
                "n_particles": 30,
                "box_width": 0.06,
                "measurement.points": {"O": [0.0, 0.02]},
                "measurement.profile.bin_height": 0.005,
                "measurement.profile.wall_clearance": 0.01,
                "measurement.profile.floor_clearance": 0.005,
                "measurement.profile.surface_clearance": 0.01,
            },
        ),
        "large_n3000": ("small_case1", {"n_particles": 3000, "box_width": 1.5}),
        "unstable_dt": ("small_case1", {"testing.dt_factor": 50.0}),
        "capped": ("small_case1", {"deposition.max_time": 0.07}),
    },
    "knobs.yaml": {
        "knob_default": ("small_case1", knob()),
        "knob_safety_0p3": ("small_case1", knob(time_step__safety_factor=0.3)),
        "knob_safety_0p7": ("small_case1", knob(time_step__safety_factor=0.7)),
        "knob_safety_0p9": ("small_case1", knob(time_step__safety_factor=0.9)),
        "knob_unbalanced_0p001": ("small_case1", knob(equilibrium__unbalanced_force=0.001)),
        "knob_unbalanced_0p05": ("small_case1", knob(equilibrium__unbalanced_force=0.05)),
        "knob_kinetic_1em7": ("small_case1", knob(equilibrium__kinetic_energy=1.0e-7)),
        "knob_kinetic_1em5": ("small_case1", knob(equilibrium__kinetic_energy=1.0e-5)),
        "knob_damping_0p1": ("small_case1", knob(deposition__damping=0.1)),
        "knob_damping_0p4": ("small_case1", knob(deposition__damping=0.4)),
    },
}


@pytest.mark.quick
@pytest.mark.parametrize("name", sorted(BASES))
def test_each_small_scene_differs_from_the_studys_by_its_table(name):
    scenes = library()
    assert differences(scenes[name], scenes[BASES[name]["from"]]) == BASES[name]["changes"]


@pytest.mark.quick
@pytest.mark.parametrize("path", sorted(DIFFERENCES))
def test_each_small_config_differs_from_its_base_by_its_table(path):
    raw = yaml.safe_load((REPO / "config" / path).read_text())["scenes"]
    scenes, bases = load(REPO / "config" / path)["scenes"], library()
    got = {name: (raw[name]["from"], differences(scene, bases[raw[name]["from"]])) for name, scene in scenes.items()}
    assert got == DIFFERENCES[path]


@pytest.mark.quick
@pytest.mark.parametrize("path", sorted(DIFFERENCES))
def test_no_small_scene_restates_a_value_of_its_base(path):
    """A small config's scene says only what it changes: none of its own simulation or measurement
    keys repeats the value its base already has (a value the schema fills, such as the knobs' pinned
    defaults, is the scene's own)."""
    raw = yaml.safe_load((REPO / "config" / path).read_text())["scenes"]
    bases = library()
    restated = []
    for name, scene in raw.items():
        base = bases[scene["from"]]
        for part in ("simulation", "measurement"):
            mine, theirs = flat(scene.get(part) or {}), flat(base.get(part, {}))
            restated += [f"scenes.{name}.{part}.{k}" for k, v in mine.items() if k in theirs and theirs[k] == v]
    assert not restated, restated
