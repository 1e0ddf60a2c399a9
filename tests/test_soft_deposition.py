"""deposition.stiffness_factor (the soft deposition, a Case 2 speed lever): a deposition at f·E,
then every contact back to E.

Oracles: YADE's own contact stiffnesses read back after the stiffening against the closed forms of
Ip2_FrictMat_FrictMat_FrictPhys at E; the stable time step's closed form; statics of the recorded
pre-load packing (the floor and walls carry its weight)."""

import json
import math
import subprocess

import numpy as np
import pytest

from scene_util import REPO, YADE, load, run_scene

pytestmark = pytest.mark.slow  # real YADE scenes (tests/README.md: not in the quick tier)

E, NU, RHO, G, SAFETY = 1.0e10, 0.5, 2600.0, 9.81, 0.6  # schema defaults / scene values
CASE2 = {
    "n_particles": 400,
    "box_width": 0.4,
    "deposition": {"friction_deg": 0.0, "stiffness_factor": 0.1},
    "loading": {
        "friction_deg": 30.0,
        "footing_width": 0.045,
        "surface_load": 10000.0,
        "approach": "load",
        "ramp_time": 0.2,
        "switch_ke_ratio": 1e-4,
    },
}


def run_probe(root, factor):
    cfg = dict(CASE2, name="probe", deposition=dict(CASE2["deposition"], stiffness_factor=factor))
    cfg.pop("loading")
    (root / "probe.json").write_text(json.dumps(cfg))
    proc = subprocess.run(
        YADE + [str(REPO / "tests" / "yade_stiffen_probe.py"), str(root / "probe.json"), str(root / "out.json")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return json.loads((root / "out.json").read_text())


@pytest.fixture(scope="module")
def probe(tmp_path_factory):
    return run_probe(tmp_path_factory.mktemp("soft"), 0.1)


@pytest.fixture(scope="module")
def probe_at_E(tmp_path_factory):
    """The same seed deposited at E throughout (stiffen is then a no-op): the reference."""
    return run_probe(tmp_path_factory.mktemp("stiff"), 1.0)


def test_every_contact_and_material_is_back_at_E(probe):
    kn, ks, expected = [], [], []
    for c in probe["contacts"]:
        radii = [r for r in (c["r1"], c["r2"]) if r]
        k = 2 * E * radii[0] * radii[1] / (radii[0] + radii[1]) if len(radii) == 2 else E * radii[0]
        kn.append(c["kn"])
        ks.append(c["ks"])
        expected.append(k)
    kn, ks, expected = map(np.array, (kn, ks, expected))
    assert len(kn) > 400
    assert np.abs(kn / expected - 1).max() < 1e-9
    assert np.abs(ks / kn - NU).max() < 1e-9
    assert probe["young"] == pytest.approx([E] * len(probe["young"]), rel=1e-12)


def test_time_step_follows_the_stiffness(probe):
    """dt = 0.6·√(m_min/k_max) at E after the stiffening, 1/√f larger during the deposition; the
    radii come from the contacts (every grain of this packing touches something)."""
    r = np.array([c[k] for c in probe["contacts"] for k in ("r1", "r2") if c[k]])
    dt = SAFETY * math.sqrt(RHO * math.pi * r.min() ** 2 / (E * r.max()))
    assert probe["dt"] == pytest.approx(dt, rel=1e-3)  # the extreme radii may not both touch
    assert probe["dt_deposition"] == pytest.approx(probe["dt"] / math.sqrt(0.1), rel=1e-9)
    assert [s["name"] for s in probe["stages"]] == ["deposition", "stiffen"]
    assert probe["stages"][1]["dt"] == pytest.approx(probe["dt"], rel=1e-12)


def test_stiffened_packing_is_at_rest_with_the_forces_of_a_deposition_at_E(probe, probe_at_E):
    """At rest at E, and no contact keeps the overlap of the soft deposition (which would multiply its
    force by 1/f = 10 at E): the median and the largest contact forces (k_n·δ, read from YADE) are
    those of the same seed deposited at E throughout, within the scatter of one packing."""
    assert probe["unbalanced_force"] < 0.01 and probe["ke_ratio"] < 1e-6

    def forces(p):
        return np.sort([c["kn"] * c["overlap"] for c in p["contacts"]])[::-1]

    soft, stiff = forces(probe), forces(probe_at_E)
    assert np.median(soft) == pytest.approx(np.median(stiff), rel=0.15)
    assert soft[:5].mean() == pytest.approx(stiff[:5].mean(), rel=0.3)
    assert probe["stages"][0]["iterations"] < 0.5 * probe_at_E["stages"][0]["iterations"]


def test_case2_scene_with_soft_deposition(tmp_path):
    """The whole Case 2 scene with the lever: stages in order, the pre-load packing at E, frictional and
    at rest (early switch after the stiffening), its weight on the floor and walls, the footing loaded."""
    proc, out = run_scene(CASE2, 1, tmp_path, "soft")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    arrays, meta = load(out)
    assert [s["name"] for s in meta["stages"]] == ["deposition", "stiffen", "friction_switch", "settle", "footing"]
    dep, stiff = meta["stages"][0], meta["stages"][1]
    assert dep["dt"] == pytest.approx(meta["dt"] / math.sqrt(0.1), rel=1e-9)
    assert stiff["dt"] == pytest.approx(meta["dt"], rel=1e-12)
    pre = meta["preload"]
    assert pre["friction_deg_range"] == pytest.approx([30.0, 30.0], abs=1e-9)
    assert pre["unbalanced_force"] < 0.01
    fz = sum(f[1] for f in pre["reactions"].values())
    assert -fz / meta["total_weight"] == pytest.approx(1.0, abs=0.01)
    assert meta["footing"]["force"][1] == pytest.approx(meta["footing"]["target_force"], rel=0.02)
