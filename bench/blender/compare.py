"""Statistics of one image against another when both are Monte Carlo
estimates (no bpy: the benchmarks, the agreement test and the plot script
share it).

Each engine renders its samples as two independent halves (two seeds).
Their average A is the image compared; (a1 - a2)^2 / 4 is an unbiased
estimate of the variance of A in each pixel (var(a1 - a2) = 2 s^2 for
halves of variance s^2, and var(A) = s^2 / 2). With B (the other engine)
done the same way, per pixel

    E[(A - B)^2] = bias^2 + var(A) + var(B),

so the noise can be taken out of the measured mean squared difference and
what remains is the engines' disagreement. All figures are on luminance
Y = 0.2126 R + 0.7152 G + 0.0722 B (Rec.709), over every pixel.

Definitions (docs/addon.md, "Against Cycles"):
    mean difference      mean(A) / mean(B) - 1
    relative RMSE        sqrt(mean((A - B)^2)) / mean(B)
    noise-free relative RMSE
                         sqrt(max(0, mean((A - B)^2) - mean(vA + vB))) / mean(B)
"""

import math

import numpy as np

LUMA = np.array([0.2126, 0.7152, 0.0722])


def luminance(rgb):
    rgb = np.asarray(rgb, dtype=np.float64)
    return rgb[..., :3] @ LUMA


class Halves:
    """An engine's image from two independent halves of its samples."""

    def __init__(self, first, second):
        first, second = luminance(first), luminance(second)
        self.image = 0.5 * (first + second)
        self.variance = 0.25 * (first - second) ** 2

    @property
    def mean(self):
        return float(self.image.mean())

    @property
    def mean_variance(self):
        """The variance of the image's mean (pixels independent)."""
        return float(self.variance.sum()) / self.image.size ** 2


def agreement(test, reference):
    """Figures of `test` (Halves) against `reference` (Halves): a dict."""
    a, b = test.image, reference.image
    n = a.size
    mean_a, mean_b = float(a.mean()), float(b.mean())
    difference = mean_a / mean_b - 1.0
    # Delta method for the ratio of two independent means.
    sigma_difference = math.sqrt(test.mean_variance / mean_b ** 2
                                 + reference.mean_variance * mean_a ** 2 / mean_b ** 4)
    squared = (a - b) ** 2
    noise = test.variance + reference.variance
    excess = squared - noise  # per pixel, expectation bias^2
    mse, noise_mse = float(squared.mean()), float(noise.mean())
    excess_mean = float(excess.mean())
    excess_se = float(excess.std(ddof=1)) / math.sqrt(n)
    return {
        "pixels": n,
        "mean_test": mean_a,
        "mean_reference": mean_b,
        "mean_difference": difference,
        "mean_difference_sigma": sigma_difference,
        "relative_rmse": math.sqrt(mse) / mean_b,
        "noise_relative_rmse": math.sqrt(noise_mse) / mean_b,
        "test_noise_relative_rmse": math.sqrt(float(test.variance.mean())) / mean_b,
        "reference_noise_relative_rmse": math.sqrt(float(reference.variance.mean())) / mean_b,
        "bias_relative_rmse": math.sqrt(max(0.0, excess_mean)) / mean_b,
        # An upper confidence bound (4 standard errors) of the noise-free
        # relative RMSE, and a lower one: the test judges by these.
        "bias_relative_rmse_upper": math.sqrt(max(0.0, excess_mean + 4 * excess_se)) / mean_b,
        "bias_relative_rmse_lower": math.sqrt(max(0.0, excess_mean - 4 * excess_se)) / mean_b,
    }


def relative_rmse(image, reference, reference_variance=None):
    """sqrt(mean((image - reference)^2)) / mean(reference), luminance, with
    the reference's own noise (per-pixel variance) taken out when given."""
    a, b = luminance(image) if np.ndim(image) == 3 else image, reference
    mse = float(((a - b) ** 2).mean())
    if reference_variance is not None:
        mse = max(0.0, mse - float(np.mean(reference_variance)))
    return math.sqrt(mse) / float(b.mean())


def report(figures, label="Sunlit vs Cycles"):
    """Lines of text for the figures of agreement()."""
    f = figures
    return [
        "%s over %d pixels:" % (label, f["pixels"]),
        "  mean luminance %.5f vs %.5f: difference %+.3f%% (sigma %.3f%%)"
        % (f["mean_test"], f["mean_reference"], 100 * f["mean_difference"],
           100 * f["mean_difference_sigma"]),
        "  relative RMSE %.3f%% (noise alone %.3f%%: test %.3f%%, reference %.3f%%)"
        % (100 * f["relative_rmse"], 100 * f["noise_relative_rmse"],
           100 * f["test_noise_relative_rmse"], 100 * f["reference_noise_relative_rmse"]),
        "  noise-free relative RMSE %.3f%% (4-sigma bounds %.3f%% .. %.3f%%)"
        % (100 * f["bias_relative_rmse"], 100 * f["bias_relative_rmse_lower"],
           100 * f["bias_relative_rmse_upper"]),
    ]
