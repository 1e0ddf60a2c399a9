"""Run yade/scene.py on a config dict (real YADE, isolated network) and load its run file."""

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np

from granular.config_files import deep_merge, library

REPO = Path(__file__).resolve().parents[1]
SCENE = REPO / "yade" / "scene.py"
# the tests' own YADE scripts (tests/yade_*.py) import the scene's modules: yade/ is on their path
# through PYTHONPATH (yade/scene.py finds its siblings itself)
YADE = ["env", f"PYTHONPATH={REPO / 'yade'}", "unshare", "--net", "--map-root-user", "yade", "-n", "-x", "-j1"]


def small_simulation(block, change=None):
    """The `simulation:` block of a small scene (config/shared/small_scenes.yaml: small_case1 or
    small_case2) with the test's change merged in as a config's scene would merge it (null removes
    a key): a test's own YADE scene starts from the configs' base, not from a copy of it."""
    return deep_merge(library()[block]["simulation"], change or {}, f"{block}.simulation")


def have_yade():
    return shutil.which("yade") is not None and shutil.which("unshare") is not None


def run_scene(cfg, seed, directory, name="scene"):
    """Write cfg as JSON in directory, run the scene, return (CompletedProcess, output path)."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    cfg_path = directory / f"{name}.json"
    cfg_path.write_text(json.dumps(dict(cfg, name=name)))
    out = directory / f"{name}-{seed}.npz"
    proc = subprocess.run(
        YADE + [str(SCENE), str(cfg_path), str(seed), str(out)], capture_output=True, text=True, timeout=600
    )
    return proc, out


def load(path):
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files if k != "meta"}
        meta = json.loads(str(data["meta"]))
    return arrays, meta


def run_yade_script(script, cfg, seed, directory, name):
    """yade -n -x -j1 <script> <cfg .json> <seed> <out .json> (a test's own YADE script, real YADE,
    isolated network); asserts it ran and returns the JSON it wrote."""
    directory = Path(directory)
    cfg_path = directory / "scene.json"
    cfg_path.write_text(json.dumps(dict(cfg, name=name)))
    out = directory / "out.json"
    proc = subprocess.run(
        YADE + [str(script), str(cfg_path), str(seed), str(out)], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0 and out.exists(), proc.stdout[-2000:] + proc.stderr[-4000:]
    return json.loads(out.read_text())
