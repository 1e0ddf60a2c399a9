"""The bench's plans merge through the configs' own merge (bench/plan.py loads
src/granular/config_merge.py from its file): null removes a key, mappings merge, other values
replace, in the venv and under the Python the bench's YADE scripts run in (Debian's, with yade/ and
bench/ on the path, bench/yade), where the analysis package is not installed."""

import importlib.util
import json
import subprocess

import pytest

from granular.config_files import deep_merge
from workflow_util import REPO

BASE = {"n_particles": 300, "loading": {"approach": "until_force", "push_speed": 0.05, "after_first_reach": "stop"}}
CHANGE = {"loading": {"approach": "push", "push_speed": None, "after_first_reach": None}, "n_particles": 900}
WANT = {"n_particles": 900, "loading": {"approach": "push"}}
# Debian's Python without its site packages (-S), yade/ and bench/ on its path as bench/yade puts them
BARE = ["/usr/bin/python3", "-S", "-c"]
BARE_ENV = {"PATH": "/usr/bin:/bin", "PYTHONPATH": f"{REPO / 'yade'}:{REPO / 'bench'}"}


def bench_plan():
    spec = importlib.util.spec_from_file_location("plan", REPO / "bench" / "plan.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.quick  # Python only: no YADE scene, no Snakemake
def test_a_plan_merges_as_a_config_scene_does():
    plan = bench_plan()
    assert plan.merged(BASE, CHANGE) == deep_merge(BASE, CHANGE, "plan") == WANT
    assert BASE["loading"]["push_speed"] == 0.05  # not changed
    with pytest.raises(ValueError, match=r"^plan\.n_particles: a mapping where the block has 300$"):
        plan.merged(BASE, {"n_particles": {"x": 1}})


def test_the_bench_merges_the_same_under_debians_python_with_the_standard_library_only():
    code = "import json, sys, plan; print(json.dumps(plan.merged(json.loads(sys.argv[1]), json.loads(sys.argv[2]))))"
    args = [*BARE, code, json.dumps(BASE), json.dumps(CHANGE)]
    run = subprocess.run(args, env=BARE_ENV, capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr[-3000:]
    assert json.loads(run.stdout) == WANT
    bare = subprocess.run([*BARE, "import granular"], env=BARE_ENV, capture_output=True, text=True, timeout=60)
    assert bare.returncode != 0 and "No module named 'granular'" in bare.stderr
    yaml = subprocess.run([*BARE, "import yaml"], env=BARE_ENV, capture_output=True, text=True, timeout=60)
    assert yaml.returncode != 0  # no site packages: what plan imported is the standard library
