"""A deposit saved before run-file format 3 (no velocities or contacts in its pre-load record) is
continued by today's scene: the missing arrays are measured on the saved state, which is the pre-load
packing, and equal those of a deposit that recorded them, bit for bit (real YADE, a tiny scene)."""

import json
import subprocess

import numpy as np
import pytest

from scene_util import REPO, SCENE, YADE, load, small_simulation

pytestmark = pytest.mark.slow  # real YADE scenes (tests/README.md: not in the quick tier)

# the small Case 2 scene (300 disks, 20 D wide, 2a = 4.5 D, p = 5 kPa), stopped at the first reach
CASE2 = small_simulation("small_case2", {"loading": {"approach": "until_force", "push_speed": 0.1}})
NEW_ARRAYS = ("velocity", "contact_id", "contact_point", "contact_normal_force", "contact_shear_force")


def yade(*args):
    proc = subprocess.run(YADE + [str(a) for a in args], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    return proc.stdout


def test_an_older_deposit_gets_its_preload_contacts_measured(tmp_path):
    cfg = tmp_path / "case2.json"
    cfg.write_text(json.dumps(dict(CASE2, name="case2")))
    deposit, old = tmp_path / "1.yade.gz", tmp_path / "old.yade.gz"
    yade(SCENE, "--deposit", cfg, 1, deposit)
    yade(REPO / "tests" / "yade_old_deposit.py", deposit, old)
    yade(SCENE, "--from-deposit", deposit, cfg, 1, tmp_path / "new.npz")
    log = yade(SCENE, "--from-deposit", old, cfg, 1, tmp_path / "upgraded.npz")
    assert "measured" in log and "older deposit" in log
    new, new_meta = load(tmp_path / "new.npz")
    upgraded, upgraded_meta = load(tmp_path / "upgraded.npz")
    assert set(new) == set(upgraded)
    for name in NEW_ARRAYS:
        assert len(new[f"preload_{name}"]) > 0
        assert np.array_equal(new[f"preload_{name}"], upgraded[f"preload_{name}"]), name
    for name in new:  # and the footing stage continued the same packing
        assert np.array_equal(new[name], upgraded[name]), name
    assert new_meta["footing"] == upgraded_meta["footing"]
