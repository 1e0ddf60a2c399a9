"""yade/measure.py's per-grain extensive stress against YADE's own utils.bodyStressTensors() on a real
settled packing (built and deposited through yade/stages.py, in one YADE process:
tests/yade_stress_vs_bodystress.py). bodyStressTensors is YADE's C++ implementation and shares no
code with measure.py; multiplied back by the sphere volume 4/3 π r³ it divides by, transposed (its
first index is the force) and with the sign flipped (compression negative), it is the run file's Σ."""

import pytest

from scene_util import REPO, have_yade, run_yade_script

pytestmark = pytest.mark.slow  # real YADE scenes (tests/README.md: not in the quick tier)

SCRIPT = REPO / "tests" / "yade_stress_vs_bodystress.py"
# 300 disks, 20 D wide, frictional (so contacts carry shear forces): ~2 s of YADE
SCENE = {"n_particles": 300, "box_width": 0.2, "deposition": {"friction_deg": 30.0}}


def compare(tmp_path, cfg, seed=1):
    return run_yade_script(SCRIPT, cfg, seed, tmp_path, "bodystress")


def test_grain_stress_matches_yade_body_stress_tensors(tmp_path):
    assert have_yade(), "needs Debian's yade and unshare (tools/install.sh)"
    res = compare(tmp_path, SCENE)
    # a real packing: every grain measured, about 3 contacts per grain, at rest
    assert res["n_grains"] == 300 and res["n_contacts"] > 2.5 * 300, res
    assert res["unbalanced_force"] < 0.01, res
    assert res["max_shear_over_max_normal"] > 1e-3, res  # tangential forces are in the sums
    assert res["max_abs_sigma"] > 0 and res["max_off_plane"] == 0.0, res
    # Round-off: each entry is a sum of ≤ ~6 products of ~1e-3 m × ~1e2 N; float64 sums agree to a
    # few ulp of the largest |Σ| (measured 1.7e-16). 1e-12 leaves room for summation order and is
    # 1e8 below any physical error (a missing contact, a wrong branch or sign is O(1)).
    assert res["max_rel_diff"] < 1e-12, res
