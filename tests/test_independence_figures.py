"""The correlation and measured-frame figures are readable (the checks of tests/test_figures.py):
on the default config's sizes (16 packings of ~90 band grains, a 280-grain packing sample, one Case 2
packing), on no band at all, and read back from JSON (NaN written as null)."""

import json

import numpy as np
import pytest

from granular.figures import band_correlation
from granular.io.outputs import nan_to_none
from granular.stats import correlation as co
from granular.stats import grain_bands
from granular.studies import measured_frame
from test_figures import check, data_axes, rendered  # noqa: F401  (rendered is a fixture)

pytestmark = pytest.mark.quick  # starts neither YADE nor Snakemake (tests/README.md)

D = 0.01
CFG = {"bin_width_D": 0.5, "max_distance_D": 20.0, "max_lag": 20, "block_grains": 25, "min_units": 8, "bootstrap": 50}
APP = {"quantile": 0.95, "trials": 500, "n_values": [1, 2, 3, 5, 10, 20, 50, 100, 200, 500]}


def scene(rng, case, packings, grains, sample):
    bands = []
    for _ in range(packings):
        v = rng.gamma(3.0, 1 / 3.0, grains)
        bands.append(
            {
                "x": np.sort(rng.uniform(0, grains * D, grains)),
                "ratio": {c: v for c in grain_bands.COMPONENTS},
                "residual": {c: v - 1 for c in grain_bands.COMPONENTS},
            }
        )
    corr = co.band_correlation(bands, D, CFG, APP["n_values"], seed=1)
    frame = measured_frame.frame_table(bands, corr, CFG, APP, seed=1)
    band = {
        "h": 0.1,
        "half_height": 0.005,
        "wall_clearance": 0.05,
        "points": ["O"],
        "packing_sample": sample,
        "correlation": corr,
        "frame": frame,
    }
    return json.loads(json.dumps(nan_to_none({"case": case, "bands": [band]}), allow_nan=False))


@pytest.fixture(scope="module")
def scenes():
    rng = np.random.default_rng(0)
    return {
        "case1": scene(rng, 1, 16, 90, False),
        "case2": scene(rng, 2, 1, 90, False),
        "packing": scene(rng, 1, 1, 280, True),
    }


def test_correlation_figure(scenes, rendered):  # noqa: F811
    fig = rendered("correlation", band_correlation.correlation_figure, scenes)
    check(fig, "correlation_figure")
    assert len(data_axes(fig)) == 3


def test_frame_figure(scenes, rendered):  # noqa: F811
    fig = rendered("frame", band_correlation.frame_figure, scenes)
    check(fig, "frame_figure")
    title = data_axes(fig)[0].get_title()
    assert "= 100: Erlang 0.170" in title and "packing, h = 0.1 m: measured" in title


def test_no_band_gives_a_notice(rendered):  # noqa: F811
    for name, fn in (
        ("correlation", band_correlation.correlation_figure),
        ("frame", band_correlation.frame_figure),
    ):
        fig = rendered(f"{name}_none", fn, {})
        check(fig, name, count=False)
        assert not data_axes(fig)
