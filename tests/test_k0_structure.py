"""K₀ and its structure over packings (src/granular/analysis/k0_structure.py): the correlation's
interval covers what it claims, and a scene whose K₀ is set by its horizontal contacts says so."""

import numpy as np
import pytest
import xarray as xr
from scipy import stats

from granular.analysis import k0_structure as ks  # the module
from granular.io.ensemble_dataset import FABRIC_VARIABLES

pytestmark = pytest.mark.quick  # starts neither YADE nor Snakemake (tests/README.md)

REPS, M, RHO = 400, 12, 0.6


def coverage(scale):
    """Share of REPS bivariate normal samples of M packings whose interval (Fisher-z half-width × scale
    about the estimate) holds RHO."""
    rng = np.random.default_rng(44)
    cov = [[1.0, RHO], [RHO, 1.0]]
    hits = 0
    for _ in range(REPS):
        x, y = rng.multivariate_normal([0, 0], cov, M).T
        c = ks.correlation(x, y)
        z, lo = np.arctanh(c["r"]), np.arctanh(c["ci"][0])
        half = (z - lo) * scale
        hits += np.tanh(z - half) <= RHO <= np.tanh(z + half)
    return hits / REPS


def test_the_correlation_interval_covers_95_percent_and_a_narrower_or_wider_one_does_not():
    band = 3 * np.sqrt(0.95 * 0.05 / REPS)
    assert abs(coverage(1.0) - 0.95) <= band
    assert coverage(0.7) < 0.95 - band
    assert coverage(1.4) > 0.95 + band


def synthetic(n=16, seed=3):
    """A scene whose packings' K₀ is the lattice relation of their H/W, the lattice angle unrelated."""
    rng = np.random.default_rng(seed)
    h_over_w = rng.uniform(0.2, 0.5, n)
    data = {k: ("run", rng.uniform(0.1, 0.9, n)) for k in FABRIC_VARIABLES}
    data["H_over_W"] = ("run", h_over_w)
    data["K0"] = ("run", 1 / 3 + 2 * h_over_w / np.sqrt(3) + rng.normal(0, 0.005, n))
    data["lattice_angle"] = ("run", rng.normal(0, 4, n))
    data["hexatic_order"] = ("run", rng.uniform(0.85, 0.95, n))
    data["psi6_shared"] = ("run", rng.uniform(0.5, 0.9, n))
    return xr.Dataset(data)


def test_a_scene_set_by_its_horizontal_contacts_shows_it():
    ds = synthetic()
    ok = np.ones(ds.sizes["run"], bool)
    out = ks.scene_k0_structure(ds, ok)
    h = out["drivers"]["H_over_W"]
    assert h["r"] > 0.95 and h["ci"][0] > 0.8 and h["n"] == 16
    angle = out["drivers"]["lattice_angle"]
    assert angle["ci"][0] < 0 < angle["ci"][1]
    m = out["means"]["K0_horizontal"]
    x = ds["K0_horizontal"].values
    assert m["mean"] == pytest.approx(x.mean())
    half = stats.t.ppf(0.975, 15) * x.std(ddof=1) / 4
    assert m["ci"] == pytest.approx([x.mean() - half, x.mean() + half])
    cols = ks.structure_columns(out)
    assert cols["H_over_W"] == pytest.approx(ds["H_over_W"].values.mean())
    rows = ks.driver_rows({"s": {"case": 2, "k0_structure": out}})
    assert {r["driver"] for r in rows} == set(ks.DRIVERS)


def test_a_dataset_without_the_fabric_has_no_entry_and_nan_columns():
    ds = xr.Dataset({"K0": ("run", np.ones(5))})
    assert ks.scene_k0_structure(ds, np.ones(5, bool)) is None
    assert all(np.isnan(v) for v in ks.structure_columns(None).values())
    assert np.isnan(ks.correlation([1, 2, 3], [1, 2, 3])["r"])  # fewer than MIN_PACKINGS
