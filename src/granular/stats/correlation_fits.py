"""The curve ρ(r) described (stats/correlation.py): the exponential fit c·exp(−r/ℓ) and the zero
crossing, for one row of ρ or many at once (a bootstrap's resamples)."""

import numpy as np

MIN_PAIRS = 20  # a distance bin with fewer pairs is reported but not fitted


def exponential_fit(r, rho, npairs, max_distance):
    """(c, ℓ) of ρ(r) = c exp(−r/ℓ) fitted by weighted least squares (weights ∝ pair counts) over the
    bins with at least MIN_PAIRS pairs; c in [0, 1] (the decay of a positive short-range
    correlation: a negative lobe drives c to 0, where ℓ means nothing), ℓ in [0.02, max_distance];
    NaN when fewer than 3 bins can be fitted. One component; exponential_fits does several."""
    return tuple(float(v) for v in exponential_fits(r, np.asarray(rho, float)[None, :], npairs, max_distance)[0])


GOLDEN = (np.sqrt(5.0) - 1.0) / 2.0


def exponential_fits(r, rho, npairs, max_distance, grid_points=65, tolerance=1e-6):
    """exponential_fit of every row of rho (C, B) at once: (C, 2) array of (c, ℓ).

    The least squares are profiled: for a given ℓ the best c is linear (clipped to [0, 1]), so the
    fit is a one-dimensional search over log ℓ: a grid of `grid_points` over the bounds (one grid for
    every row), then a golden-section search within ± one grid step of its minimum,
    down to a bracket of `tolerance` (ℓ to a relative 1e-6; the best point evaluated is kept). This is
    the global minimum within the bounds where the profile is unimodal at the grid's scale (scipy's
    curve_fit, used before, finds a local one and was 95 % of the bootstrap's time). npairs: (B,) for
    every row, or (C, B), one per row (a bootstrap's resamples fitted at once)."""
    r, rho = np.asarray(r, float), np.atleast_2d(np.asarray(rho, float))
    npairs = np.broadcast_to(np.asarray(npairs, float), rho.shape)  # (B,) or one row per row of rho
    out = np.full((len(rho), 2), np.nan)
    good = np.isfinite(rho) & (npairs >= MIN_PAIRS)
    fit = good.sum(1) >= 3
    if not fit.any():
        return out
    w = np.where(good, npairs, 0.0)[fit]  # a bin left out weighs 0
    y = np.where(good, rho, 0.0)[fit]
    wy, wyy = w * y, (w * y * y).sum(1)
    lmin, lmax = np.log(0.02), np.log(max(max_distance, 0.02))

    def profile(ey, ee):  # the best c and Σ w (y − c e)² from Σ w y e and Σ w e²
        c = np.clip(ey / np.where(ee > 0, ee, 1.0), 0.0, 1.0)
        return c, np.reshape(wyy, (-1,) + (1,) * (np.ndim(ey) - 1)) - 2.0 * c * ey + c * c * ee

    def at(t):  # (c, ssr) of every row at its own log ℓ t (rows,)
        e = np.exp(-r[None, :] / np.exp(t)[:, None])
        return profile((wy * e).sum(1), (w * e * e).sum(1))

    grid = np.linspace(lmin, lmax, grid_points)
    e = np.exp(-r[None, :] / np.exp(grid)[:, None])  # (G, B)
    c, ssr = profile(
        np.einsum("cb,gb->cg", wy, e), np.einsum("cb,gb->cg", w, e * e)
    )  # (rows, G); einsum: correlations()
    i = np.argmin(ssr, axis=1)
    rows = np.arange(len(y))
    best_t, best_c, best_s = grid[i], c[rows, i], ssr[rows, i]
    step = grid[1] - grid[0]
    a, b = np.maximum(best_t - step, lmin), np.minimum(best_t + step, lmax)
    x1, x2 = b - GOLDEN * (b - a), a + GOLDEN * (b - a)
    (c1, f1), (c2, f2) = at(x1), at(x2)
    for _ in range(int(np.ceil(np.log(tolerance / (2 * step)) / np.log(GOLDEN)))):
        for x, cx, fx in ((x1, c1, f1), (x2, c2, f2)):
            take = fx < best_s
            best_t, best_c, best_s = np.where(take, x, best_t), np.where(take, cx, best_c), np.where(take, fx, best_s)
        left = f1 <= f2  # the minimum is in [a, x2]: x2 ← x1, a new x1; else in [x1, b]
        a, b = np.where(left, a, x1), np.where(left, x2, b)
        x_new = np.where(left, b - GOLDEN * (b - a), a + GOLDEN * (b - a))
        c_new, f_new = at(x_new)
        x1, c1, f1, x2, c2, f2 = (
            np.where(left, x_new, x2),
            np.where(left, c_new, c2),
            np.where(left, f_new, f2),
            np.where(left, x1, x_new),
            np.where(left, c1, c_new),
            np.where(left, f1, f_new),
        )
    for x, cx, fx in ((x1, c1, f1), (x2, c2, f2)):
        take = fx < best_s
        best_t, best_c = np.where(take, x, best_t), np.where(take, cx, best_c)
        best_s = np.where(take, fx, best_s)
    out[fit, 0], out[fit, 1] = best_c, np.exp(best_t)
    return out


def zero_crossing(r, rho, npairs):
    """First distance where ρ(r) reaches 0 (linear between bin centres with at least MIN_PAIRS
    pairs); 0 when the first such bin is already ≤ 0, NaN when ρ stays positive. One row rho (B,);
    zero_crossings does several."""
    return float(zero_crossings(r, np.asarray(rho, float)[None, :], npairs)[0])


def zero_crossings(r, rho, npairs):
    """zero_crossing of every row of rho (C, B) at once; npairs (B,) or (C, B)."""
    r, rho = np.asarray(r, float), np.atleast_2d(np.asarray(rho, float))
    good = np.isfinite(rho) & (np.broadcast_to(np.asarray(npairs, float), rho.shape) >= MIN_PAIRS)
    rows, bins = np.arange(len(rho)), np.arange(rho.shape[1])
    below = good & (rho <= 0)
    first = np.argmax(below, axis=1)  # the first good bin at or below 0
    last_good = np.maximum.accumulate(np.where(good, bins[None, :], -1), axis=1)  # latest good bin up to each bin
    prev = np.where(first > 0, last_good[rows, np.maximum(first - 1, 0)], -1)  # the good bin before it
    p = np.maximum(prev, 0)
    with np.errstate(all="ignore"):
        cross = r[p] + (r[first] - r[p]) * rho[rows, p] / (rho[rows, p] - rho[rows, first])
    return np.where(~below.any(1), np.nan, np.where(prev < 0, 0.0, cross))
