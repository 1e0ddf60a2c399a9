"""Geometric start packing: sequential drop-and-roll deposition (Visscher & Bolsterli, Nature 239,
504, 1972) of disks into the box [−L/2, L/2] × [0, ∞).

Each disk, in the given order, starts at a random x, falls straight down to its first contact, then
rolls over its support (keeping contact) until it rests on two supports that straddle its centre,
on the floor, or against a side wall; a disk that rolls past its support's equator falls again.
The result touches but does not overlap, and every disk is geometrically supported, so YADE only
has to build the contact forces (yade/PROTOCOL.md measures the gain). Pure numpy: runs under
Debian's Python inside yade."""
import math

import numpy as np

EPS = 1e-12


def deposit(r, L, rng, max_moves=10000):
    """x, h of disks with radii r dropped in order at x uniform in [−L/2 + r, L/2 − r]."""
    n = len(r)
    if n and 2 * np.max(r) > L:
        raise ValueError(f"drop_and_roll: a disk of diameter {2 * np.max(r):.4g} m does not fit the {L:.4g} m box")
    xs, hs = np.empty(n), np.empty(n)
    for i, ri in enumerate(r):
        x = -L / 2 + ri + (L - 2 * ri) * rng.random()
        xs[i], hs[i] = _settle(x, math.inf, ri, xs[:i], hs[:i], r[:i], L, max_moves)
    return xs, hs


def _settle(x, h, r, xs, hs, rs, L, max_moves):
    for _ in range(max_moves):
        h, support = _drop(x, h, r, xs, hs, rs)
        while support is not None:            # roll over `support` until resting or falling off
            event = _roll(x, h, r, support, xs, hs, rs, L)
            if event is None:                 # past the equator: falls from beside the support
                x = xs[support] + math.copysign(r + rs[support], x - xs[support])
                h = hs[support]
                break
            x, h, hit = event
            if hit is None or min(xs[support], xs[hit]) <= x <= max(xs[support], xs[hit]):
                return x, h                   # against a wall, or cradled by two supports
            support = hit                     # the new contact is behind: roll over it instead
        else:
            return x, h                       # on the floor
    raise RuntimeError(f"drop_and_roll: a disk found no rest in {max_moves} moves")


def _drop(x, h, r, xs, hs, rs):
    """Fall straight down from (x, h): the first disk touched, or the floor (support None)."""
    reach = r + rs
    dx = np.abs(xs - x)
    near = dx < reach - EPS
    if near.any():
        heights = hs[near] + np.sqrt(reach[near] ** 2 - dx[near] ** 2)
        below = heights <= h + EPS
        if below.any():
            k = np.argmax(np.where(below, heights, -np.inf))
            if heights[k] > r:
                return float(heights[k]), int(np.flatnonzero(near)[k])
    return r, None


def _roll(x, h, r, j, xs, hs, rs, L):
    """Roll around disk j away from its top: the first contact (x, h, disk or None for a wall)
    before the equator, or None if there is none."""
    R = r + rs[j]
    right = x >= xs[j]
    wall_x = L / 2 - r if right else -L / 2 + r
    if abs(x - wall_x) <= EPS:                  # already against the wall it would roll towards
        return x, h, None
    theta0 = math.atan2(h - hs[j], x - xs[j])
    best = None                                 # (angle, hit)
    d_x, d_h = xs - xs[j], hs - hs[j]
    d = np.hypot(d_x, d_h)
    R2 = r + rs
    cand = (d < R + R2 - EPS) & (d > np.abs(R - R2) + EPS)
    cand[j] = False
    if cand.any():
        idx = np.flatnonzero(cand)
        dd = d[idx]
        a = (R * R - R2[idx] ** 2 + dd ** 2) / (2 * dd)
        half = np.arccos(np.clip(a / R, -1.0, 1.0))
        base = np.arctan2(d_h[idx], d_x[idx])
        for sign in (1.0, -1.0):
            ang = np.mod(base + sign * half + math.pi, 2 * math.pi) - math.pi
            if right:
                ok = (ang >= 0) & (ang < theta0 - EPS)
                if ok.any():
                    k = np.argmax(np.where(ok, ang, -np.inf))
                    if best is None or ang[k] > best[0]:
                        best = (ang[k], int(idx[k]))
            else:
                ang = np.where(ang < 0, ang + 2 * math.pi, ang)
                ok = (ang > theta0 + EPS) & (ang <= math.pi)
                if ok.any():
                    k = np.argmin(np.where(ok, ang, np.inf))
                    if best is None or ang[k] < best[0]:
                        best = (ang[k], int(idx[k]))
    c = (wall_x - xs[j]) / R
    if abs(c) <= 1:
        wall_ang = math.acos(c)
        if (right and wall_ang < theta0 - EPS and (best is None or wall_ang > best[0])) or (
                not right and wall_ang > theta0 + EPS and (best is None or wall_ang < best[0])):
            best = (wall_ang, None)
    if best is None:
        return None
    ang, hit = best
    return xs[j] + R * math.cos(ang), hs[j] + R * math.sin(ang), hit
