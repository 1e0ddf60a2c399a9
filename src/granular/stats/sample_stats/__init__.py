"""The statistics of one sample that the analysis calls (applied per scene and point by
granular.analysis), each a function of plain arrays that returns JSON-ready dicts (floats, lists),
at confidence level `level` (default 0.95) everywhere; see docs/science.md, "Statistics". With
`units` (the unit of every sample: the blocks of one packing's grains, a point's packings when it
is pooled with its mirror) the errors are over the units (granular.stats.clustered, which this
package calls and which calls none of it).

| module | holds |
|---|---|
| `means` | the mean and its Student-t interval, a positive mean's interval on the log scale, the t tests of a paired difference and of a mean ratio, the mean and spread of per-packing values |
| `distribution_fits` | the exponential, Laplace and Gamma fits with their KS tests, the median's interval, the families compared by AIC |
| `regression` | least squares and York's errors-in-variables line, with Φ* = arctan(slope) |
| `rotation` | the rotation of the mean tensor's principal axes with Fieller's interval |
| `finite` | the finite values of a sample (and their units) every statistic is taken on |

Every public function is importable from here, `sample_stats.sample_mean(...)`, as the callers
write it."""

from granular.stats.sample_stats.distribution_fits import (
    NORMAL_FAMILIES,
    SHEAR_FAMILIES,
    compare_families,
    exponential_analysis,
    gamma_fit,
    gamma_shape_interval,
    laplace_analysis,
    laplace_scale_ci,
    median_ci,
)
from granular.stats.sample_stats.means import (
    mean_and_spread,
    mean_difference_test,
    mean_ratio_test,
    positive_mean_interval,
    sample_mean,
)
from granular.stats.sample_stats.regression import linear_regression, york_regression
from granular.stats.sample_stats.rotation import mean_tensor_rotation, rotation_result

__all__ = [
    "NORMAL_FAMILIES",
    "SHEAR_FAMILIES",
    "compare_families",
    "exponential_analysis",
    "gamma_fit",
    "gamma_shape_interval",
    "laplace_analysis",
    "laplace_scale_ci",
    "linear_regression",
    "mean_and_spread",
    "mean_difference_test",
    "mean_ratio_test",
    "mean_tensor_rotation",
    "median_ci",
    "positive_mean_interval",
    "rotation_result",
    "sample_mean",
    "york_regression",
]
