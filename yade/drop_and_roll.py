"""Geometric start packing: sequential drop-and-roll deposition (Visscher & Bolsterli, Nature 239,
504, 1972) of disks into the box [−L/2, L/2] × [0, ∞).

Each disk, in the given order, starts at a random x and moves under its weight over the disks placed
before it, which do not move: it falls straight down to its first contact, then rolls over its
support (keeping contact, downhill) to the next contact, and a disk that reaches its support's
equator falls again. It stops when it is **supported** by the floor, the walls and the disks placed
before it (disks placed later never count), that is when

1. it touches the floor; or
2. it touches two of them on opposite sides of its centre, a and b, that can carry its weight with
   compressive contact forces: ẑ = f_a n_a + f_b n_b with f_a, f_b ≥ 0, where n is the unit normal
   from the contact partner's centre to the disk's centre (a wall's normal points into the box).
   In practice: two disks below its centre on either side of it; a wall and a disk below its
   centre on the other side; or a disk below on one side and a disk above on the other that wedges
   it (the upper contact's normal flatter than the lower one's); or
3. it sits exactly on top of a disk (contact normal vertical) and touches something on each side,
   so that it can roll neither way (a column of disks between two walls).

A disk that only balances on top of one disk (nothing on one side) rolls off it. "Touches" means a
gap below `GAP_TOL` · r; "exactly on top" or "on one side" is decided with |n_x| against `NORMAL_TOL`,
so ties (equal disks touching exactly, disks at the same x, a disk exactly at a wall) are decided
the same way every time. The result touches but does not overlap (beyond round-off), and every disk
is geometrically supported, so YADE only has to build the contact forces (docs/measurements/start-packing.md
measures the gain). Pure numpy, deterministic for a given rng: runs under Debian's Python inside yade."""

import math

import numpy as np

GAP_TOL = 1e-9  # a gap below GAP_TOL · r is a contact (round-off is ~1e-13 r at L = 10 m)
NORMAL_TOL = 1e-10  # |n_x| ≤ NORMAL_TOL: the contact is vertical (exactly above or below)


def deposit(r, L, rng, max_moves=10000):
    """x, h of disks with radii r dropped in order at x uniform in [−L/2 + r, L/2 − r]."""
    r = np.asarray(r, dtype=float)
    n = len(r)
    if n and 2 * np.max(r) > L:
        raise ValueError(f"drop_and_roll: a disk of diameter {2 * np.max(r):.4g} m does not fit the {L:.4g} m box")
    r_max = float(np.max(r)) if n else 0.0
    xs, hs = np.empty(n), np.empty(n)
    for i in range(n):
        ri = float(r[i])
        x = -L / 2 + ri + (L - 2 * ri) * rng.random()
        xs[i], hs[i] = _settle(x, ri, xs[:i], hs[:i], r[:i], L, r_max, max_moves)
    return xs, hs


def supported(nx, nz):
    """Rules 2 and 3 of the module docstring on the unit contact normals (nx, nz) of one disk."""
    left, right = nx > NORMAL_TOL, nx < -NORMAL_TOL  # partner left / right of the centre
    if left.any() and right.any():
        cross = nx[left][:, None] * nz[right][None, :] - nz[left][:, None] * nx[right][None, :]
        if (cross > NORMAL_TOL).any():  # ẑ strictly inside their cone
            return True
        under = (np.abs(nx) <= NORMAL_TOL) & (nz > 0)
        return bool(under.any())  # on top of one, blocked both ways
    return False


def _settle(x, r, xs, hs, rs, L, r_max, max_moves):
    lo, hi = -L / 2 + r, L / 2 - r  # range of the centre
    h = math.inf
    for _ in range(max_moves):
        if h <= r * (1 + GAP_TOL):
            return x, h  # on the floor
        near = np.flatnonzero(np.abs(xs - x) < 3 * (r + r_max))
        cx, ch, cr = xs[near], hs[near], rs[near]
        if h == math.inf:
            h = _drop(x, h, r, cx, ch, cr)
            continue
        dx, dh = x - cx, h - ch
        d = np.hypot(dx, dh)
        touch = d - (r + cr) <= GAP_TOL * r
        nx, nz = dx[touch] / d[touch], dh[touch] / d[touch]
        ids = near[touch]
        wall_nx = [1.0] * int(x - lo <= GAP_TOL * r) + [-1.0] * int(hi - x <= GAP_TOL * r)
        all_nx = np.concatenate((nx, wall_nx))
        all_nz = np.concatenate((nz, np.zeros(len(wall_nx))))
        if supported(all_nx, all_nz):
            return x, h
        below = nz > NORMAL_TOL
        if not below.any():
            h = _drop(x, h, r, cx, ch, cr)  # nothing under it: falls
            continue
        bx = nx[below]
        if (bx > NORMAL_TOL).any() or not (all_nx < -NORMAL_TOL).any():
            k, right = int(np.argmin(bx)), True  # supports on the left (or only under it)
        else:
            k, right = int(np.argmax(bx)), False
        pivot = int(ids[below][k])  # the steepest support: the others let go
        x, h = _roll(x, h, r, pivot, right, cx, ch, cr, near, lo, hi)
    raise RuntimeError(f"drop_and_roll: a disk found no rest in {max_moves} moves")


def _drop(x, h, r, cx, ch, cr):
    """Fall straight down from (x, h): the height of the first disk contact, or of the floor."""
    reach = r + cr
    dx = np.abs(cx - x)
    over = dx < reach - GAP_TOL * r  # disks whose column it falls through
    if over.any():
        top = ch[over] + np.sqrt(reach[over] ** 2 - dx[over] ** 2)
        top = top[top <= h + GAP_TOL * r]  # the ones below it, not beside/above
        if top.size and top.max() > r:
            return float(top.max())
    return r


def _roll(x, h, r, pivot, right, cx, ch, cr, near, lo, hi):
    """Roll around disk `pivot` (index into the placed disks), to the right or left, from (x, h)
    down to the first event: a new disk contact, a wall, the floor, or the pivot's equator."""
    j = int(np.flatnonzero(near == pivot)[0])
    px, ph = float(cx[j]), float(ch[j])
    R = r + float(cr[j])
    theta0 = math.atan2(h - ph, x - px)
    u_end = theta0 if right else math.pi - theta0  # sweep angle to the equator
    u_tol = 0.5 * GAP_TOL * r / R  # nearer: a contact it already has
    best = u_end

    def sweep(theta):  # angle swept to reach theta
        return np.mod(theta0 - theta if right else theta - theta0, 2 * math.pi)

    dx, dh = cx - px, ch - ph
    d = np.hypot(dx, dh)
    R2 = r + cr
    cand = (d < R + R2) & (d > np.abs(R - R2))
    cand[j] = False
    if cand.any():
        dd, r2 = d[cand], R2[cand]
        a = (R * R - r2**2 + dd**2) / (2 * dd)
        half = np.arccos(np.clip(a / R, -1.0, 1.0))
        base = np.arctan2(dh[cand], dx[cand])
        for u in (sweep(base + half), sweep(base - half)):
            u = u[(u > u_tol) & (u < best)]
            if u.size:
                best = float(u.min())
    c = ((hi if right else lo) - px) / R  # the wall it rolls towards
    if abs(c) <= 1:
        u = float(sweep(math.acos(c)))
        if u_tol < u < best:
            best = u
    if ph < r:  # a small pivot: the floor comes first
        s = math.asin((r - ph) / R)
        u = float(sweep(s if right else math.pi - s))
        if u_tol < u < best:
            best = u
    if best == u_end:  # the equator: it leaves the pivot
        return px + (R if right else -R), ph
    theta = theta0 - best if right else theta0 + best
    x, h = px + R * math.cos(theta), ph + R * math.sin(theta)
    return min(max(x, lo), hi), max(h, r)
