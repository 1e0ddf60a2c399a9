"""Buried frame: Monte Carlo CV₉₅ against the Erlang closed form."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "workflow" / "scripts"))

from granular import application as app


def test_erlang_closed_form_limits():
    # 𝒩 = 1: exponential, p95 = −ln 0.05 · mean
    assert app.erlang_cv95(1) == pytest.approx(-np.log(0.05) - 1)
    # large 𝒩: Gaussian limit z/√𝒩
    assert app.erlang_cv95(10_000) == pytest.approx(app.gaussian_cv95(10_000), rel=0.01)


def test_monte_carlo_agrees_with_erlang_within_mc_error():
    rows = app.application_table([1, 2, 5, 10, 50, 200], trials=10_000, seed=7)
    for row in rows:
        assert abs(row["cv95_mc"] - row["cv95_erlang"]) < 3.5 * row["cv95_mc_se"], row
        assert row["cv_mc"] == pytest.approx(row["inv_sqrt_N"], rel=0.05)
        lo, hi = row["cv95_mc_ci"]
        assert lo < row["cv95_mc"] < hi


def test_measured_sample_bootstrap():
    rng = np.random.default_rng(3)
    measured = rng.exponential(5.0, 4000)
    rows = app.application_table([1, 10], trials=10_000, seed=1, empirical=measured)
    for row in rows:
        # an exponential measured sample gives the Erlang value up to its own sampling error
        assert row["cv95_measured"] == pytest.approx(row["cv95_erlang"], abs=4 * row["cv95_measured_se"] + 0.03)
    # a narrower measured distribution (Gamma shape 4) gives a smaller CV₉₅ than the exponential
    narrow = app.application_table([10], trials=5_000, seed=2, empirical=rng.gamma(4.0, 1.0, 4000))[0]
    assert narrow["cv95_measured"] < 0.75 * narrow["cv95_erlang"]


def test_seeded():
    a = app.application_table([3], trials=2000, seed=11)
    b = app.application_table([3], trials=2000, seed=11)
    assert a == b
