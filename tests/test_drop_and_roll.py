"""The drop-and-roll start packing (yade/drop_and_roll.py, pure numpy): no overlaps, inside the box,
every disk supported by the floor, the walls and the disks placed before it (the module docstring's
rest rule, checked here by an oracle written from the positions alone), deterministic in the seed;
for equal radii, a wide spread, and exact ties (equal disks touching exactly, disks at the same x, a
disk exactly at a wall)."""

import itertools
import time

import numpy as np
import pytest

from granular.checkout import yade_module

pytestmark = pytest.mark.quick  # starts neither YADE nor Snakemake (tests/README.md)

drop_and_roll = yade_module("drop_and_roll")  # yade/drop_and_roll.py: numpy only

L, R_MEAN = 0.2, 0.005
TOUCH = 1e-8  # oracle: a gap below TOUCH · r is a contact (looser than the module's 1e-9)
OVERLAP = 1e-9  # allowed overlap, relative to the smaller radius


def radii(n, spread, rng):
    return R_MEAN * (1 + spread * (2 * rng.random(n) - 1))


def packing(n=600, seed=3, spread=0.05, width=L):
    rng = np.random.default_rng(seed)
    r = radii(n, spread, rng)
    x, h = drop_and_roll.deposit(r, width, rng)
    return x, h, r


class FixedDraws:
    """A stand-in for numpy's Generator whose random() cycles through given values: exact ties."""

    def __init__(self, values):
        self.values = itertools.cycle(values)

    def random(self):
        return next(self.values)


# --- the oracle: which disks are not supported, from positions (and the deposition order) only ---


def contact_normals(i, x, h, r, width):
    """Unit normals towards disk i from the earlier disks it touches and from the walls it touches."""
    d = np.hypot(x[:i] - x[i], h[:i] - h[i])
    touching = np.flatnonzero(d - r[:i] - r[i] < TOUCH * r[i])
    normals = [((x[i] - x[j]) / d[j], (h[i] - h[j]) / d[j]) for j in touching]
    if x[i] - r[i] + width / 2 < TOUCH * r[i]:
        normals.append((1.0, 0.0))  # left wall pushes to the right
    if width / 2 - x[i] - r[i] < TOUCH * r[i]:
        normals.append((-1.0, 0.0))
    return np.array(normals).reshape(-1, 2)


def carried(normals, side=1e-10):
    """Can two of these contacts, one on each side of the centre, carry the weight with compressive
    forces (ẑ = f_a n_a + f_b n_b, f ≥ 0)? Or does the disk sit exactly on top of one contact and
    touch something on both sides (it can roll neither way)?"""
    left = [n for n in normals if n[0] > side]
    right = [n for n in normals if n[0] < -side]
    for a in left:
        for b in right:
            m = np.array([[a[0], b[0]], [a[1], b[1]]])
            if abs(np.linalg.det(m)) < 1e-9:
                continue  # opposite normals: no upward force
            f = np.linalg.solve(m, [0.0, 1.0])
            if (f >= -1e-9).all():
                return True
    on_top = any(abs(n[0]) <= side and n[1] > 0 for n in normals)
    return bool(on_top and left and right)


def unsupported(x, h, r, width):
    """Indices of the disks that are neither on the floor nor carried by earlier disks and walls."""
    return [
        i for i in range(len(x)) if not h[i] - r[i] < TOUCH * r[i] and not carried(contact_normals(i, x, h, r, width))
    ]


def old_style_check(i, x, h, r):
    """The check this file had before the equal-disks fix: any touching disk counts, later ones included."""
    d = np.hypot(x - x[i], h - h[i]) - r - r[i]
    d[i] = np.inf
    contacts = np.flatnonzero(d < 1e-9)
    return (h[contacts] < h[i]).any() and x[contacts].min() <= x[i] <= x[contacts].max()


def assert_valid(x, h, r, width):
    n = len(x)
    assert np.isfinite(x).all() and np.isfinite(h).all()
    dist = np.hypot(x[:, None] - x[None, :], h[:, None] - h[None, :])
    np.fill_diagonal(dist, np.inf)
    assert dist.min() > 0.5 * r.min(), "two centres (nearly) coincide"
    gap = (dist - r[:, None] - r[None, :]) / np.minimum(r[:, None], r[None, :])
    worst = np.unravel_index(np.argmin(gap), gap.shape)
    assert gap.min() > -OVERLAP, f"disks {worst} overlap by {-gap.min():.3g} r"
    assert (x - r >= -width / 2 - OVERLAP * r).all() and (x + r <= width / 2 + OVERLAP * r).all()
    assert (h - r >= -OVERLAP * r).all()
    bad = unsupported(x, h, r, width)
    assert not bad, f"{len(bad)} of {n} disks unsupported, first {bad[:5]}"


# --- the oracle can fail ---


def test_oracle_rejects_a_disk_held_only_by_a_disk_resting_on_it():
    r = np.ones(3)
    s, u = (0.0, 1.0), (2 * np.cos(np.pi / 4), 1 + 2 * np.sin(np.pi / 4))
    t = (u[0] + 2 * np.cos(np.pi / 4), u[1] + 2 * np.sin(np.pi / 4))
    x, h = np.array([s[0], u[0], t[0]]), np.array([s[1], u[1], t[1]])
    # U leans on S (it would roll off to the right); T, placed after U, rests on U's upper right
    assert old_style_check(1, x, h, r)  # the old check let U pass
    assert 1 in unsupported(x, h, r, width=20.0)
    # a disk floating between the walls of a one-disk-wide column, a later disk on top of it
    # (the later one sits on it, between the walls: only the floating one is flagged)
    x, h = np.zeros(2), np.array([3.0, 5.0])
    assert unsupported(x, h, np.ones(2), width=2.0) == [0]


def test_oracle_rejects_balancing_on_top_and_accepts_real_rests():
    r = np.ones(6)
    # 0, 1 touching on the floor; 2 in their pocket; 3 exactly on top of 2 (nothing beside it)
    x = np.array([-1.0, 1.0, 0.0, 0.0, 5.0, 5.0 + 2 * np.cos(np.pi / 3)])
    h = np.array([1.0, 1.0, 1 + np.sqrt(3), 3 + np.sqrt(3), 1.0, 1 + 2 * np.sin(np.pi / 3)])
    # 4 on the floor; 5 leans on 4's right shoulder and touches the right wall
    width = 2 * (x[5] + 1)
    assert unsupported(x, h, r, width) == [3]
    # a column of disks between two walls: each one sits exactly on the one below
    x, h = np.zeros(4), 1.0 + 2 * np.arange(4)
    assert unsupported(x, h, np.ones(4), width=2.0) == []


def test_the_module_rest_rule_agrees_with_the_oracle_on_the_hand_made_cases():
    wedge = [(0.5, 0.8660254), (-0.9, -0.4358899)]  # steep support left, overhang right
    loose = [(0.5, 0.8660254), (-0.5, -0.8660254)]  # overhang too steep: it slides out
    for normals in (
        wedge,
        loose,
        [(0.0, 1.0)],
        [(0.0, 1.0), (1.0, 0.0), (-1.0, 0.0)],
        [(0.6, 0.8), (-1.0, 0.0)],
        [(-0.6, 0.8), (-1.0, 0.0)],
        [(1.0, 0.0), (-1.0, 0.0)],
    ):
        n = np.array(normals)
        assert drop_and_roll.supported(n[:, 0], n[:, 1]) == carried(n), normals
    assert carried(np.array(wedge)) and not carried(np.array(loose))


# --- the module on packings ---


@pytest.mark.parametrize("spread", [0.0, 0.05, 0.3, 0.9, 0.99])
def test_packing_is_valid_for_any_spread(spread):
    x, h, r = packing(n=600, spread=spread)
    assert_valid(x, h, r, L)


def test_equal_disks_of_the_issue_no_longer_pile_up():
    # before the equal-disks fix: 300 equal radii, L = 0.15, default_rng(1) gave 10 656 overlapping pairs
    rng = np.random.default_rng(1)
    r = np.full(300, 0.005)
    x, h = drop_and_roll.deposit(r, 0.15, rng)
    assert_valid(x, h, r, 0.15)


@pytest.mark.parametrize(
    "draws",
    [
        [0.5],
        [0.0],
        [0.999999999],
        [k / 9 for k in range(10)],
        [0.0, 1 / 9, 0.5, 4 / 9, 8 / 9, 1 / 3, 2 / 3, 1.0 - 1e-12],
    ],
    ids=["same-x", "left-wall", "right-wall", "lattice", "lattice-mixed"],
)
def test_exact_ties(draws):
    # equal disks at x on a 2r lattice (L − 2r = 9 · 2r): exactly touching rows, disks exactly on
    # top of others, disks exactly against a wall
    r = np.full(200, 0.005)
    x, h = drop_and_roll.deposit(r, 0.1, FixedDraws(draws))
    assert_valid(x, h, r, 0.1)


def test_exact_ties_on_a_lattice_build_a_triangular_packing():
    # the same lattice draws: every disk lands in a pocket (or against a wall) of a perfect
    # triangular packing, rows r√3 apart, alternate rows shifted by r
    r = 0.005
    x, h = drop_and_roll.deposit(np.full(60, r), 0.1, FixedDraws([k / 9 for k in range(10)]))
    row, col = (h - r) / (r * np.sqrt(3)), x / r
    assert np.allclose(row, np.round(row), atol=1e-9) and np.allclose(col, np.round(col), atol=1e-9)
    assert ((np.round(row) + np.round(col)) % 2 == 1).all()
    assert np.allclose(np.sort(x[:10]), -0.045 + 0.01 * np.arange(10)) and np.allclose(h[:10], r)


def test_packing_is_dense_like_a_pour_and_deterministic():
    x, h, r = packing()
    top = np.sort(h + r)[-20:].mean()
    solid = np.sum(np.pi * r**2) / (L * top)
    assert 0.74 < solid < 0.84  # the poured packings measure ≈ 0.79
    x2, h2, _ = packing()
    assert np.array_equal(x, x2) and np.array_equal(h, h2)
    x3, _, _ = packing(seed=4)
    assert not np.array_equal(x, x3)


def test_a_full_column_of_identical_disks_builds_upward():
    rng = np.random.default_rng(0)
    r = np.full(30, 0.5 * L)  # one disk per row: must stack
    x, h = drop_and_roll.deposit(r, L, rng)
    assert np.allclose(x, 0.0) and np.allclose(np.diff(np.sort(h)), L)
    assert_valid(x, h, r, L)
    with pytest.raises(ValueError):
        drop_and_roll.deposit(np.array([0.6 * L]), L, rng)  # wider than the box


@pytest.mark.parametrize("spread", [0.0, 0.05])
def test_the_brief_size_stays_fast(spread):
    rng = np.random.default_rng(1)
    r = radii(5000, spread, rng)
    cpu = time.process_time()
    x, h = drop_and_roll.deposit(r, 1.0, rng)
    assert time.process_time() - cpu < 10.0  # ≈ 1 s here
    gap = np.hypot(np.diff(x), np.diff(h)) - r[1:] - r[:-1]
    assert np.isfinite(gap).all()
