"""The drop-and-roll start packing (yade/drop_and_roll.py, pure numpy): no overlaps, inside the box,
every disk geometrically supported, deterministic in the seed."""
import sys

import numpy as np
import pytest

from conftest import REPO

sys.path.insert(0, str(REPO / "yade"))
import drop_and_roll  # noqa: E402

L, R_MEAN = 0.2, 0.005


def packing(n=600, seed=3):
    rng = np.random.default_rng(seed)
    r = R_MEAN * (1 + 0.05 * (2 * rng.random(n) - 1))
    x, h = drop_and_roll.deposit(r, L, rng)
    return x, h, r


def gaps(x, h, r):
    d = np.hypot(x[:, None] - x[None, :], h[:, None] - h[None, :]) - r[:, None] - r[None, :]
    np.fill_diagonal(d, np.inf)
    return d


def test_disks_do_not_overlap_and_stay_in_the_box():
    x, h, r = packing()
    assert gaps(x, h, r).min() > -1e-9
    assert (x - r).min() >= -L / 2 - 1e-12 and (x + r).max() <= L / 2 + 1e-12
    assert (h - r).min() >= -1e-12


def test_every_disk_rests_on_the_floor_a_wall_or_two_straddling_disks():
    x, h, r = packing()
    touch = gaps(x, h, r) < 1e-9
    for i in range(len(x)):
        if abs(h[i] - r[i]) < 1e-9:
            continue                                          # on the floor
        contacts = np.flatnonzero(touch[i])
        assert (h[contacts] < h[i]).any(), f"disk {i} has nothing below it"
        if abs(abs(x[i]) - (L / 2 - r[i])) < 1e-9:
            continue                                          # against a wall, on a disk
        # two contact normals on either side of the vertical can carry the weight: the centre lies
        # between the supports (one of them may sit a little higher than the centre)
        xs = x[contacts]
        assert xs.min() <= x[i] <= xs.max(), f"disk {i} is not cradled by its supports"


def test_packing_is_dense_like_a_pour_and_deterministic():
    x, h, r = packing()
    top = np.sort(h + r)[-20:].mean()
    solid = np.sum(np.pi * r ** 2) / (L * top)
    assert 0.74 < solid < 0.84                                # the poured packings measure ≈ 0.79
    x2, h2, _ = packing()
    assert np.array_equal(x, x2) and np.array_equal(h, h2)
    x3, _, _ = packing(seed=4)
    assert not np.array_equal(x, x3)


def test_a_full_column_of_identical_disks_builds_upward():
    rng = np.random.default_rng(0)
    r = np.full(30, 0.5 * L)                                  # one disk per row: must stack
    x, h = drop_and_roll.deposit(r, L, rng)
    assert np.allclose(x, 0.0) and np.allclose(np.diff(np.sort(h)), L)
    with pytest.raises(ValueError):
        drop_and_roll.deposit(np.array([0.6 * L]), L, rng)    # wider than the box
