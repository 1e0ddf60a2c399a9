"""The finite values of a sample, and of a sample with units (the unit of every value:
stats/clustered.py), that every statistic of the package is computed on."""

import numpy as np


def finite(x):
    """The finite values of x, flattened."""
    x = np.asarray(x, float).ravel()
    return x[np.isfinite(x)]


def finite_with_units(x, units):
    """(finite values of x, their units) for a sample with units (clustered.py)."""
    x = np.asarray(x, float).ravel()
    keep = np.isfinite(x)
    return x[keep], np.asarray(units, int).ravel()[keep]
