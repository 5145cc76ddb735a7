"""A disc on the sky drawn into an equirectangular map by its exact
coverage: the share of each pixel's solid angle it covers, from n x n
subsamples per pixel, each weighted by its solid angle (cos of its
elevation). Blender's layout (sunlit.h): u = 0.5 looks along +X, azimuth
grows to the left (phi = 2 pi (0.5 - u)), v = 0 is the zenith.

Only the rows the disc can reach are subsampled (a row farther in
elevation than the disc's radius is farther from its centre than that),
so a small sun on a large map costs a few rows, not the whole map."""

import math

import numpy as np


def disc_coverage(width, centre, radius_deg, n=8):
    """height x width coverage in [0, 1] of the disc of `radius_deg` around
    the unit vector `centre` (x, y, z; z up), height = width // 2."""
    height = width // 2
    centre = np.asarray(centre, dtype=np.float64)
    centre = centre / np.linalg.norm(centre)
    radius = math.radians(radius_deg)
    elevation = math.asin(max(-1.0, min(1.0, float(centre[2]))))
    # The rows whose elevations meet [elevation - radius, elevation + radius],
    # one row more each side.
    first = max(0, int(math.floor((0.5 - (elevation + radius) / math.pi) * height)) - 1)
    last = min(height, int(math.ceil((0.5 - (elevation - radius) / math.pi) * height)) + 1)
    rows = np.arange(first, last)
    cos_r = math.cos(radius)
    covered = np.zeros((rows.size, width))
    weight = np.zeros(rows.size)
    for j in range(n):
        e = np.pi * (0.5 - (rows + (j + 0.5) / n) / height)
        weight += np.cos(e) * n
        for i in range(n):
            phi = 2 * np.pi * (0.5 - (np.arange(width) + (i + 0.5) / n) / width)
            dot = (np.cos(e)[:, None] * (np.cos(phi)[None, :] * centre[0]
                                         + np.sin(phi)[None, :] * centre[1])
                   + np.sin(e)[:, None] * centre[2])
            covered += (dot >= cos_r) * np.cos(e)[:, None]
    coverage = np.zeros((height, width))
    coverage[first:last] = covered / weight[:, None]
    return coverage
