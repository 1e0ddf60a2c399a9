"""The scene model (granular.scene): built from a scene's config, written into the datasets as one
attribute and read back from it, with hand-computed footing numbers."""

import json
import re

import pytest
import xarray as xr

from granular import scene as scene_model
from granular.scene import ATTRIBUTE, Footing, Scene, SceneConfigError, check_scene
from scene_util import REPO
from workflow_util import smoke_config


def scene_of_config(name, config):
    s = config["scenes"][name]
    return Scene.from_config(name, s["case"], s["simulation"], s["measurement"])


@pytest.mark.quick
def test_case1_has_no_footing_and_case2_its_load_and_target_force():
    config = smoke_config()
    case1, case2 = scene_of_config("case1", config), scene_of_config("case2", config)
    assert case1.case == 1 and not case1.loaded and case1.footing is None
    assert case2.case == 2 and case2.loaded
    # the smoke config's footing: 2a = 0.045 m, p = 5 kPa: a = 0.0225 m, 2a·p = 225 N/m
    assert case2.footing.half_width == pytest.approx(0.0225)
    assert case2.footing.target_force == pytest.approx(0.045 * 5000.0)
    assert case2.points == {"O": (0.0, 0.06), "A": (0.04, 0.06)} and case2.mirror
    # the held footing (the schema's default approach) has no push speed of its own
    assert case2.footing.approach == "push" and case2.footing.push_speed is None


@pytest.mark.quick
def test_the_stopped_footing_gets_the_schemas_defaults():
    loading = {"footing_width": 0.045, "surface_load": 44400.0, "friction_deg": 30.0, "approach": "until_force"}
    footing = Footing.from_loading(loading)
    assert (footing.push_speed, footing.after_first_reach) == (0.05, "stop")
    assert footing.target_force == pytest.approx(1998.0)  # 0.045 m × 44 400 Pa
    faster = Footing.from_loading(dict(loading, push_speed=0.1, after_first_reach="rest"))
    assert (faster.push_speed, faster.after_first_reach) == (0.1, "rest")


@pytest.mark.quick
def test_round_trip_through_the_attribute():
    scene = scene_of_config("case2", smoke_config())
    assert Scene.from_json(scene.to_json()) == scene
    json.loads(scene.to_json())  # plain JSON: a netCDF attribute any reader can parse


@pytest.mark.quick
def test_a_dataset_is_read_through_its_attribute_and_an_older_one_through_its_configs():
    config = smoke_config()
    s = config["scenes"]["case2"]
    old_attrs = {
        "scene": "case2",
        "case": 2,
        "simulation_config": json.dumps(s["simulation"]),
        "measurement_config": json.dumps(s["measurement"]),
    }
    assert Scene.of_dataset(xr.Dataset(attrs=old_attrs)) == scene_of_config("case2", config)
    # with the attribute, the attribute is what counts (here a footing of another width)
    other = Footing(width=0.03, surface_load=5000.0, friction_deg=30.0, approach="push")
    model = Scene.from_json(scene_of_config("case2", config).to_json())
    model = Scene(**{**model.__dict__, "footing": other})
    ds = xr.Dataset(attrs=dict(old_attrs, **{ATTRIBUTE: model.to_json()}))
    assert Scene.of_dataset(ds).footing.width == 0.03


def test_every_dataset_of_a_run_carries_its_scene(smoke_run):
    workdir, _ = smoke_run
    config = smoke_config()
    for name in config["scenes"]:
        for file in ("ensemble.nc", "grains.nc"):
            with xr.open_dataset(workdir / "results" / "smoke" / name / file) as ds:
                assert Scene.of_dataset(ds) == scene_of_config(name, config), (name, file)
                assert ATTRIBUTE in ds.attrs


def smoke_scene(name="case2"):
    return json.loads(json.dumps(smoke_config()["scenes"][name]))


@pytest.mark.quick
@pytest.mark.parametrize(
    "name, change, top, named",
    [
        ("case2", lambda s: s["simulation"].pop("loading"), 1.0, "scenes.s.simulation.loading: missing"),
        (
            "case1",
            lambda s: s["simulation"].update(loading={"footing_width": 0.045}),
            1.0,
            "a case: 1 scene has no footing",
        ),
        ("case2", lambda s: s["simulation"]["loading"].update(footing_width=0.2), 1.0, "loading.footing_width: 0.2 m"),
        # the smoke case1 box is 0.12 m wide: walls at ±0.06 m
        ("case1", lambda s: s["measurement"]["points"].update(O=[0.06, 0.05]), 1.0, "points.O: x = 0.06 m is outside"),
        ("case1", lambda s: s["measurement"]["points"].update(O=[0.0, 0.0]), 1.0, "points.O: h = 0.0 m is not above"),
        ("case1", lambda s: None, 0.05, "points.O: h = 0.06 m is above any possible surface"),
        # V^c = 0.0144 m² is a square 0.12 m wide: as wide as the box
        (
            "case1",
            lambda s: s["measurement"].update(control_volume=0.0144),
            1.0,
            "control_volume: 0.0144 m² is a square",
        ),
        ("case1", lambda s: s["measurement"].update(control_volume=0.0049), 0.065, "taller than any possible packing"),
    ],
)
def test_a_scene_that_cannot_run_is_refused_naming_the_key(name, change, top, named):
    scene = smoke_scene(name)
    check_scene(name, scene, 1.0)  # as the smoke config has it: runnable
    change(scene)
    with pytest.raises(SceneConfigError, match="scenes.") as err:
        check_scene("s", scene, top)
    assert named in str(err.value), str(err.value)


@pytest.mark.quick
def test_sample_names_are_made_and_read_by_the_scene_model():
    assert scene_model.mirror_name("A") == "A_m" and scene_model.pooled_name("A") == "A+A_m"
    assert scene_model.packing_sample_name("B") == "B_packing"
    for name, base, mirror, pooled, packing in [
        ("A", "A", False, False, False),
        ("A_m", "A", True, False, False),
        ("A+A_m", "A", False, True, False),
        ("B_packing", "B", False, False, True),
        ("O_mid", "O_mid", False, False, False),  # a point whose own name ends in neither suffix
    ]:
        assert scene_model.base_point(name) == base
        assert scene_model.is_mirror(name) is mirror
        assert scene_model.is_pooled(name) is pooled
        assert scene_model.is_packing_sample(name) is packing


SPELLED = re.compile(r'\}_m\b|"_m"|\}_packing|"\+"|\.endswith\("_m|removesuffix\("_m|\[:-2\]')


@pytest.mark.quick
def test_no_module_spells_the_sample_names_itself():
    """The mirror, pooled and packing-sample names are the scene model's (granular.scene); a module
    that builds or parses them itself would drift from it (issue: they were spelled in five)."""
    roots = [REPO / "src", REPO / "workflow", REPO / "yade"]
    files = [p for r in roots for p in r.rglob("*") if p.suffix in (".py", ".smk") or p.name == "Snakefile"]
    found = [
        f"{p.relative_to(REPO)}:{i}: {line.strip()}"
        for p in files
        if p != REPO / "src" / "granular" / "scene.py"
        for i, line in enumerate(p.read_text().splitlines(), 1)
        if SPELLED.search(line.split("#")[0])
    ]
    assert not found, "\n".join(found)
