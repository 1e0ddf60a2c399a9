"""The band CCDF figure is readable (the checks of tests/test_figures.py) on a Case 2 result with
four regions, on a Case 1 result from one wide packing (no interval), and on no band (a notice), all
read back from JSON (NaN written as null)."""

import json

import numpy as np
import pytest

from granular.analysis import bands
from granular.figures import bands as band_figures
from granular.io.outputs import nan_to_none
from granular.stats import band_samples
from test_band_samples import BAND, BOX, CASE2, A, grains_as_continuum
from test_figures import check, data_axes, rendered  # noqa: F401  (rendered is a fixture)

pytestmark = pytest.mark.quick  # starts neither YADE nor Snakemake (tests/README.md)


def result(packings, params, a, loaded, n=3000):
    rng = np.random.default_rng(9)
    samples = []
    for k in range(1, packings + 1):
        g = grains_as_continuum(params, n=n, seed=k)
        g["stress"] = g["stress"] * rng.exponential(1.0, (n, 1, 1))
        samples.append(band_samples.packing_sample(k, g, params, a, "surface", BAND, BOX, [0.1, 0.2]))
    res = bands.scene_tests(
        band_samples.pooled(samples),
        loaded,
        {"bootstrap": 99, "below": 0.1},
        {"block_grains": 25, "min_units": 8},
        0.95,
        1,
    )
    out = {"scene": "case2" if loaded else "packing", "level": 0.95, "results": res}
    return json.loads(json.dumps(nan_to_none(out), allow_nan=False))


def test_case2_regions(rendered):  # noqa: F811
    fig = rendered("band_ccdf_case2", band_figures.band_ccdf_figure, result(8, CASE2, A, True))
    check(fig, "band_ccdf_figure")
    assert len(data_axes(fig)) == 3


def test_one_wide_packing(rendered):  # noqa: F811
    fig = rendered(
        "band_ccdf_packing",
        band_figures.band_ccdf_figure,
        result(1, {"H": 0.5, "gamma": 2.1e4, "K0": 0.78}, 0.0, False, 600),
    )
    check(fig, "band_ccdf_figure")


def test_no_band_gives_a_notice(rendered):  # noqa: F811
    fig = rendered("band_ccdf_none", band_figures.band_ccdf_figure, {"scene": "case1", "level": 0.95, "results": []})
    check(fig, "band_ccdf_figure", count=False)
    assert not data_axes(fig)
