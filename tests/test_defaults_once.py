"""Each footing default is written once, in workflow/schemas/simulation.schema.yaml, and each analysis
default once, in workflow/schemas/analysis.schema.yaml: no module of the scene, the analysis, the
workflow's scripts, the bench or the tools repeats one as a literal fallback, and a shipped config
that leaves a key out runs the schema's value. The study's protocol is the schema's default, so the
paper config and the default config run the same Case 2 physics. What the footing's keys mean (the
target force 2a·p, the until_force approach) is written once, in yade/scene_config.py, and the mirror
suffix once, in src/granular/scene.py: everything else asks them."""

import ast
import json
import re

import pytest
import yaml

from granular.checkout import yade_module
from granular.config_files import load as load_config
from granular.scene import Footing, loading_defaults
from workflow_util import REPO

SCHEMA = yaml.safe_load((REPO / "workflow" / "schemas" / "simulation.schema.yaml").read_text())
LOADING = SCHEMA["properties"]["loading"]["properties"]
ANALYSIS = yaml.safe_load((REPO / "workflow" / "schemas" / "analysis.schema.yaml").read_text())["properties"]
CODE = [
    p for folder in ("src", "yade", "workflow/scripts", "bench", "tools") for p in sorted((REPO / folder).rglob("*.py"))
]
SCENE_MODEL = REPO / "src" / "granular" / "scene.py"
YADE_CONFIG = REPO / "yade" / "scene_config.py"


def scalar_defaults(props):
    """key → default of every key with a number or string default, nested blocks included."""
    out = {}
    for key, spec in props.items():
        if isinstance(spec.get("default"), (int, float, str)) and not isinstance(spec["default"], bool):
            out[key] = spec["default"]
        out.update(scalar_defaults(spec.get("properties", {})))
    return out


def literal_fallbacks(text):
    """(key, value) of every `.get("key", <literal>)` in a module's code."""
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "get":
            if len(node.args) == 2 and isinstance(node.args[0], ast.Constant):
                try:
                    yield node.args[0].value, ast.literal_eval(node.args[1])
                except ValueError:  # not a literal: a name, a call
                    continue


def where(pattern, allowed=()):
    """The modules of CODE (but `allowed`) whose text matches the regular expression."""
    return [str(p.relative_to(REPO)) for p in CODE if p not in allowed and re.search(pattern, p.read_text())]


@pytest.mark.quick
def test_no_module_repeats_a_footing_default():
    keys = [k for k, spec in LOADING.items() if "default" in spec]
    assert {"approach", "push_speed", "after_first_reach"} <= set(keys)
    found = []
    for path in CODE:
        text = path.read_text()
        for key in keys:
            # a literal fallback (.get("push_speed", 0.05)) or a module constant DEFAULT_PUSH_SPEED
            if re.search(rf"""\.get\(\s*["']{key}["']\s*,""", text) or re.search(
                rf"^DEFAULT_{key.upper()}\b", text, re.M
            ):
                found.append(f"{path.relative_to(REPO)}: {key}")
    assert not found, found


@pytest.mark.quick
def test_no_module_repeats_an_analysis_default():
    defaults = scalar_defaults(ANALYSIS)
    assert {"load_level", "block_grains", "min_units", "bootstrap"} <= set(defaults)
    found = [
        f"{path.relative_to(REPO)}: .get({key!r}, {value!r})"
        for path in CODE
        for key, value in literal_fallbacks(path.read_text())
        if key in defaults and value == defaults[key]
    ]
    assert not found, found


@pytest.mark.quick
def test_the_guards_literal_fallback_finder_sees_one():
    assert list(literal_fallbacks('cfg.get("load_level", "surface"); cfg.get("x", y)')) == [("load_level", "surface")]


@pytest.mark.quick
def test_the_footings_meaning_is_written_once():
    """No module compares the approach with "until_force" but the YADE side's config module (through a
    name), and none multiplies the footing's width by its surface load but that module."""
    assert where(r"""==\s*["']until_force["']|["']until_force["']\s*==""") == []
    product = r"""width\b["'\]]*\s*\*\s*[\w.\[\]"']*surface_load|surface_load\b["'\]]*\s*\*\s*[\w.\[\]"']*width"""
    assert where(product) == ["yade/scene_config.py"]
    assert re.search(product, 'self.target = load["footing_width"] * load["surface_load"]')


@pytest.mark.quick
def test_the_mirror_suffix_is_spelt_once():
    """Only the scene model writes the mirror's name suffix onto a point's name (a placeholder's or a
    point's such as "A"); every other module asks mirror_name."""
    spelt = r"""(\}|\b[A-Z])_m["']"""
    assert where(spelt, allowed=(SCENE_MODEL,)) == []
    assert re.search(spelt, 'mirror = f"{name}_m"') and re.search(spelt, '{"A_m": [-0.08, 0.35]}')
    assert not re.search(spelt, '"force_N_per_m"')


@pytest.mark.quick
def test_the_scene_model_takes_the_schemas_defaults():
    assert loading_defaults() == {k: s["default"] for k, s in LOADING.items() if "default" in s}
    bare = Footing.from_loading({"footing_width": 0.045, "surface_load": 44400.0, "friction_deg": 30.0})
    assert bare.approach == LOADING["approach"]["default"] == "until_force"  # the study's protocol
    assert bare.push_speed == LOADING["push_speed"]["default"]
    assert bare.after_first_reach == LOADING["after_first_reach"]["default"] == "stop"


def validated(name, scene):
    """The scene's simulation block as YADE reads it (yade/scene_config.py: defaults filled)."""
    config = load_config(REPO / "config" / name)
    checker = yade_module("scene_config")
    with open(checker.SCHEMA) as handle:
        schema = yaml.safe_load(handle)
    return checker._check(json.loads(json.dumps(config["scenes"][scene]["simulation"])), schema, "")


@pytest.mark.quick
def test_the_paper_config_runs_the_default_configs_case2():
    paper, default = validated("paper.yaml", "case2"), validated("config.yaml", "case2")
    assert paper == default
    assert paper["loading"]["approach"] == "until_force" and paper["loading"]["after_first_reach"] == "hold"


def test_the_paper_configs_plan_writes_until_force_case2_scenes(tmp_path):
    """The workflow itself, on config/paper.yaml: the Case 2 scene JSON its plan hands to YADE
    (rule scene_config, the one job run here) is the study's protocol, and the same physics as the
    default config's, every default filled in."""
    from workflow_util import snakemake

    for name, study in (("paper.yaml", "paper"), ("config.yaml", "default")):
        snakemake(tmp_path, f"results/{study}/case2/scene.json", configfile=REPO / "config" / name, timeout=300)
    paper = json.loads((tmp_path / "results" / "paper" / "case2" / "scene.json").read_text())
    default = json.loads((tmp_path / "results" / "default" / "case2" / "scene.json").read_text())
    assert paper["loading"]["approach"] == "until_force" and paper["loading"]["after_first_reach"] == "hold"
    assert paper == default
