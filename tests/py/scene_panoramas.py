"""Synthetic panoramas of every kind sunlit_classify_scene tells apart, to judge
the classification on: an interior lit by ceiling lamps and a window, a
studio with softboxes over a white floor, CIE daylight skies with and
without their sun, a sunset, and night scenes with street lamps.

The classifier decides from measurements (a solar disc, open sky, colour, the
dark surround of a studio, absolute levels), so every map here is built from
a small physical model of its scene with those quantities where they would be
in a photograph: lamps of a real size, colour and luminance, walls lit by
them with the inverse-square law, skies from the library's own CIE/IES
renderer in cd/m^2. Real files are also damaged, and a classifier that only
works on clean data is of no use, so make_ugly() adds what lossy HDR files
carry: codec noise, with small negative channels beside bright pixels and
in near-black ones, channels clipped at a ceiling, half-float quantisation.

Each builder takes (seed, width) and returns (rgb, nits_per_unit, kind):
rgb a float32 H x W x 3 equirectangular map (H = W / 2) in linear Rec.709,
Blender's mapping (top row the zenith, the centre looking along +X, u
growing towards -Y; azimuths are from north +Y towards east +X);
nits_per_unit the cd/m^2 of one unit of luminance when the map is
calibrated, else None; kind the name sunlit_scene_kind_name gives the kind
the map is of. ALL lists the builders by name.

    python3 tests/py/scene_panoramas.py OUT_DIR

writes every map as OUT_DIR/<name>.exr (whiteLuminance when calibrated), a
tone-mapped OUT_DIR/<name>.png and OUT_DIR/contact_sheet.png.
"""

import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "addon"))
from sunlit import native  # noqa: E402

# Rec.709 luminance (DESIGN.md section 2).
LUMINANCE_WEIGHTS = np.array([0.2126, 0.7152, 0.0722])
# The largest finite half float: a value above it is stored as infinity.
HALF_MAX = 65504.0
# The ceiling Blender's bundled lossy maps are clamped at (DESIGN.md section 5).
CLIP_CEILING = 32000.0


# ---- geometry -----------------------------------------------------------------


def pixel_directions(width):
    """Unit world directions of the pixel centres of a width x width/2 map,
    (H, W, 3) float32 (0.02 deg is ample for drawing), in Blender's
    equirectangular mapping."""
    height = width // 2
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    longitude = 2.0 * np.pi * (0.5 - u)  # 0 looks along +X; grows towards +Y
    elevation = np.pi * (0.5 - v)
    cos_e = np.cos(elevation)[:, None]
    return np.stack([cos_e * np.cos(longitude)[None, :],
                     cos_e * np.sin(longitude)[None, :],
                     np.broadcast_to(np.sin(elevation)[:, None], (height, width))],
                    axis=-1).astype(np.float32)


def pixel_solid_angles(width):
    """Solid angle (sr) of one pixel of each row, (H,)."""
    height = width // 2
    edges = np.pi * (0.5 - np.arange(height + 1) / height)
    return (2.0 * np.pi / width) * (np.sin(edges[:-1]) - np.sin(edges[1:]))


def direction(elevation, azimuth):
    """The unit vector at an elevation above the horizon and an azimuth from
    north (+Y) towards east (+X), both in degrees."""
    e, a = math.radians(elevation), math.radians(azimuth)
    return np.array([math.cos(e) * math.sin(a), math.cos(e) * math.cos(a), math.sin(e)])


def elevation_deg(directions):
    return np.degrees(np.arcsin(np.clip(directions[..., 2], -1.0, 1.0)))


def angle_to_deg(directions, axis):
    """Angle (degrees) between every direction and one unit axis."""
    return np.degrees(np.arccos(np.clip(directions @ np.asarray(axis, float), -1.0, 1.0)))


def azimuth_difference_deg(a, b):
    """Signed a - b wrapped to (-180, 180]."""
    return (np.asarray(a) - b + 180.0) % 360.0 - 180.0


def soft_inside(signed_distance, width):
    """Antialiased coverage 0..1 of a region whose edge is at signed distance
    0 (positive inside), `width` the pixel size in the same unit."""
    return np.clip(signed_distance / width + 0.5, 0.0, 1.0)


# ---- colour ------------------------------------------------------------------


def planckian_xy(cct_k):
    """CIE 1931 xy of a black body, 1667-25000 K (Kim et al. 2002 cubic
    splines of the Planckian locus); arrays welcome."""
    t = np.clip(np.asarray(cct_k, float), 1667.0, 25000.0)
    x = np.where(t <= 4000.0,
                 -0.2661239e9 / t**3 - 0.2343589e6 / t**2 + 0.8776956e3 / t + 0.179910,
                 -3.0258469e9 / t**3 + 2.1070379e6 / t**2 + 0.2226347e3 / t + 0.240390)
    y = np.where(t <= 2222.0,
                 -1.1063814 * x**3 - 1.34811020 * x**2 + 2.18555832 * x - 0.20219683,
                 np.where(t <= 4000.0,
                          -0.9549476 * x**3 - 1.37418593 * x**2 + 2.09137015 * x - 0.16748867,
                          3.0817580 * x**3 - 5.87338670 * x**2 + 3.75112997 * x - 0.37001483))
    return x, y


def daylight_xy(cct_k):
    """CIE 1931 xy of CIE daylight, 4000-25000 K (CIE 15:2004 eq. 3.3-3.4)."""
    t = np.clip(np.asarray(cct_k, float), 4000.0, 25000.0)
    x = np.where(t <= 7000.0,
                 -4.6070e9 / t**3 + 2.9678e6 / t**2 + 0.09911e3 / t + 0.244063,
                 -2.0064e9 / t**3 + 1.9018e6 / t**2 + 0.24748e3 / t + 0.237040)
    return x, -3.000 * x**2 + 2.870 * x - 0.275


def natural_light_xy(cct_k):
    """xy of light of a colour temperature as the sky and sun have it: the
    Planckian locus below 4000 K, the daylight locus above 5000 K, blended
    between so that a smooth temperature field has no seam."""
    t = np.asarray(cct_k, float)
    px, py = planckian_xy(t)
    dx, dy = daylight_xy(t)
    w = np.clip((t - 4000.0) / 1000.0, 0.0, 1.0)
    return px + w * (dx - px), py + w * (dy - py)


def rgb_of_xy(x, y):
    """Linear Rec.709 RGB of chromaticity xy with luminance exactly 1
    (XYZ -> Rec.709 matrix of IEC 61966-2-1); (..., 3)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    big_x, big_z = x / y, (1.0 - x - y) / y
    rgb = np.stack([3.2404542 * big_x - 1.5371385 - 0.4985314 * big_z,
                    -0.9692660 * big_x + 1.8760108 + 0.0415560 * big_z,
                    0.0556434 * big_x - 0.2040259 + 1.0572252 * big_z], axis=-1)
    return rgb / (rgb @ LUMINANCE_WEIGHTS)[..., None]


def lamp_rgb(cct_k):
    """Unit-luminance RGB of an incandescent-like lamp (on the Planckian locus)."""
    return rgb_of_xy(*planckian_xy(cct_k))


def daylight_rgb(cct_k):
    return rgb_of_xy(*natural_light_xy(cct_k))


def luminance(rgb):
    return np.asarray(rgb) @ LUMINANCE_WEIGHTS


def coloured(luminance_map, cct_map):
    """RGB with the given luminance and the natural-light colour of a
    temperature per pixel: how a grey CIE luminance becomes a sky."""
    return (daylight_rgb(cct_map) * np.asarray(luminance_map)[..., None]).astype(np.float32)


# ---- noise -------------------------------------------------------------------


# Cells along each axis of the periodic lattice value noise interpolates;
# each octave shifts it by a random offset, so its repetition is not seen.
NOISE_CELLS = 64


def value_noise(points, frequency, rng):
    """Smooth 3D value noise in [0, 1] at 3D points (directions, possibly
    stretched), `frequency` lattice cells per unit: seamless on the sphere,
    unlike noise over (u, v)."""
    cells = NOISE_CELLS
    lattice = rng.random(cells**3, dtype=np.float32)
    p = np.asarray(points, np.float32) * np.float32(frequency) \
        + rng.uniform(0.0, cells, 3).astype(np.float32)
    base = np.floor(p)
    f = p - base
    f = f * f * (3.0 - 2.0 * f)  # smoothstep: no creases along cell faces
    index = base.astype(np.int64) % cells
    i0, j0, k0 = index[..., 0] * cells * cells, index[..., 1] * cells, index[..., 2]
    i1 = (index[..., 0] + 1) % cells * cells * cells
    j1 = (index[..., 1] + 1) % cells * cells
    k1 = (k0 + 1) % cells
    fx, fy, fz = f[..., 0], f[..., 1], f[..., 2]

    def along_x(j, k):
        low = lattice[i0 + j + k]
        return low + fx * (lattice[i1 + j + k] - low)

    y0 = along_x(j0, k0)
    y0 = y0 + fy * (along_x(j1, k0) - y0)
    y1 = along_x(j0, k1)
    y1 = y1 + fy * (along_x(j1, k1) - y1)
    return y0 + fz * (y1 - y0)


def _directions_at(rows, cols, width):
    """Directions at fractional pixel indices (rows, cols) of a width x
    width/2 map, (len(rows), len(cols), 3); indices past the edges continue
    the mapping, so interpolation there stays smooth."""
    height = width // 2
    longitude = 2.0 * np.pi * (0.5 - (np.asarray(cols, float) + 0.5) / width)
    elevation = np.pi * (0.5 - (np.asarray(rows, float) + 0.5) / height)
    cos_e = np.cos(elevation)[:, None]
    return np.stack([cos_e * np.cos(longitude)[None, :], cos_e * np.sin(longitude)[None, :],
                     np.broadcast_to(np.sin(elevation)[:, None], (len(rows), len(cols)))],
                    axis=-1)


def _upsample(coarse, step, height, width):
    """Bilinear interpolation of samples taken every `step` pixels (from
    pixel 0, one past the last) back to height x width."""
    if step == 1:
        return coarse[:height, :width]
    r = np.arange(height) / step
    r0 = np.floor(r).astype(np.int64)
    tr = (r - r0)[:, None].astype(np.float32)
    rows = coarse[r0] * (1.0 - tr) + coarse[r0 + 1] * tr
    c = np.arange(width) / step
    c0 = np.floor(c).astype(np.int64)
    tc = (c - c0)[None, :].astype(np.float32)
    return rows[:, c0] * (1.0 - tc) + rows[:, c0 + 1] * tc


def noise_map(width, rng, base_frequency=2.0, octaves=5, persistence=0.5,
              stretch=(1.0, 1.0, 1.0), row_range=None):
    """Fractal value noise over the map's directions, mean 0.5 and within
    [0, 1], (rows, width) float32: cloud and texture patterns at several
    scales. `stretch` scales the direction's axes (clouds flattened, wood
    streaked); row_range=(start, stop) limits it to a band of rows. Each
    octave is evaluated about four samples per lattice cell and
    interpolated, which keeps a 1024-wide map fast."""
    height = width // 2
    start, stop = row_range if row_range is not None else (0, height)
    band = stop - start
    pixel_rad = 2.0 * np.pi / width
    stretch = np.asarray(stretch, np.float32)
    total = np.zeros((band, width), np.float32)
    weight, amplitude, frequency = 0.0, 1.0, base_frequency
    for _ in range(octaves):
        step = max(1, int(1.0 / (4.0 * frequency * pixel_rad * float(stretch.max()))))
        rows = start + np.arange(0, band + step, step)
        cols = np.arange(0, width + step, step)
        coarse = value_noise(_directions_at(rows, cols, width) * stretch, frequency, rng)
        total += np.float32(amplitude) * _upsample(coarse, step, band, width)
        weight += amplitude
        amplitude *= persistence
        frequency *= 2.0
    return total / np.float32(weight)


def column_azimuths(width):
    """Azimuth (degrees from north towards east) of each column's centre."""
    longitude_deg = 360.0 * (0.5 - (np.arange(width) + 0.5) / width)
    return (90.0 - longitude_deg) % 360.0


def skyline_profile(azimuths_deg, rng, lowest_deg, highest_deg, features=24):
    """Height (degrees above the horizon) of a ragged horizon of trees or
    buildings seen at each azimuth: a periodic random profile."""
    a = np.radians(np.asarray(azimuths_deg))
    profile = np.zeros_like(a)
    for harmonic in range(1, features + 1):
        profile += (rng.normal() / harmonic**0.8) * np.cos(harmonic * a + rng.uniform(0, 2 * np.pi))
    profile = (profile - profile.min()) / max(float(np.ptp(profile)), 1e-9)
    return lowest_deg + (highest_deg - lowest_deg) * profile


# ---- the defects of real files -----------------------------------------------


def quantise_to_half(rgb):
    """What storing as half floats does: values within the half range are
    rounded to half (11 significant bits, subnormals below 6.1e-5); values
    above it, which a half file cannot hold, keep their exponent and lose
    the same mantissa bits (a float file written with half precision)."""
    rgb = np.asarray(rgb, np.float32)
    in_range = np.abs(rgb) <= HALF_MAX
    halved = np.where(in_range, rgb, 0.0).astype(np.float16).astype(np.float32)
    mantissa, exponent = np.frexp(rgb)
    rounded = np.ldexp(np.round(mantissa * 2048.0) / 2048.0, exponent).astype(np.float32)
    return np.where(in_range, halved, rounded)


def make_ugly(rgb, seed, ceiling=None, noise_fraction=0.03, noise_relative=1e-4, half=True):
    """The damage of a real lossy HDR file, in the order a camera and a codec
    do it: channels clipped at `ceiling` (the sensor or the merge
    saturating), then codec error on a random `noise_fraction` of pixels,
    then half-float quantisation.

    The codec error is per channel, Gaussian, with a standard deviation of
    noise_relative times the brightest luminance of the pixel's 8 x 8 block
    (a DCT codec rings with the block's strongest value), spread
    log-uniformly from a tenth to 30 times that (heavy tailed: Blender's
    DWAB maps' negative pixels sit at 3e-5 of their block's maximum in the
    median and 5e-4 at the 90th percentile). The block value is capped at
    100 times the block's median, as a codec quantising in a log-like
    domain does not spread a sun over its block, and kept above the map's
    mean luminance. Dark pixels beside bright ones and near-black channels
    go slightly negative, in at most a fraction of a percent of the pixels
    as in those maps (none in a bright daylight map)."""
    rng = np.random.default_rng(seed + 7919)
    out = np.array(rgb, dtype=np.float32)
    if ceiling is not None:
        out = np.minimum(out, np.float32(ceiling))
    height, width = out.shape[:2]
    block = 8
    padded_h, padded_w = -(-height // block) * block, -(-width // block) * block
    y = np.zeros((padded_h, padded_w), np.float32)
    y[:height, :width] = luminance(out)
    blocks = y.reshape(padded_h // block, block, padded_w // block, block)
    scale = np.minimum(blocks.max(axis=(1, 3)),
                       100.0 * np.maximum(np.median(blocks, axis=(1, 3)), 0.0))
    scale = np.repeat(np.repeat(scale, block, axis=0), block, axis=1)[:height, :width]
    # The codec's step never falls below its floor, set by the picture's mean
    # level: near-black channels (a night's blue under sodium light) dither
    # round zero.
    solid = np.broadcast_to(pixel_solid_angles(width)[:, None], (height, width))
    mean_level = float((solid * np.maximum(y[:height, :width], 0.0)).sum() / solid.sum())
    scale = np.maximum(scale, mean_level)
    hit = np.flatnonzero(rng.random(height * width) < noise_fraction)
    spread = np.exp(rng.uniform(math.log(0.1), math.log(30.0), hit.size))
    sigma = noise_relative * spread * scale.ravel()[hit]
    flat = out.reshape(-1, 3)
    flat[hit] += (rng.normal(size=(hit.size, 3)) * sigma[:, None]).astype(np.float32)
    if half:
        out = quantise_to_half(out)
    return out.astype(np.float32)


# ---- an interior -------------------------------------------------------------


def room_with_ceiling_lamps_and_window(seed=0, width=1024):
    """A 5.8 x 4.1 x 2.7 m room seen from 1.5 m above its floor: warm white
    walls, a white ceiling, a wooden floor and door, three pendant bulbs
    (2700-3300 K, ~3 deg across, 2.5-4.5e4 cd/m^2, so their red channels,
    and the brighter ones' green, clip at the file's 32000) and a window in
    the +X wall onto a bright bluish sky above a band of trees. Surfaces
    are Lambertian, lit by the bulbs (isotropic points, cos / r^2) and the
    window (a Lambertian area source, cos cos / r^2) plus the
    interreflected light of an integrating sphere of the room's mean
    albedo. Uncalibrated: the levels are cd/m^2 but the file does not say
    so."""
    rng = np.random.default_rng(seed)
    d = pixel_directions(width)
    pixel_deg = 360.0 / width
    # Room bounds relative to the camera (m): the window wall at +X.
    low = np.array([-2.6, -2.2, -1.5])
    high = np.array([3.2, 1.9, 1.2])
    with np.errstate(divide="ignore", invalid="ignore"):
        t_axis = np.where(d > 0, high / d, np.where(d < 0, low / d, np.inf))
    face_axis = np.argmin(t_axis, axis=-1)
    t_hit = np.take_along_axis(t_axis, face_axis[..., None], axis=-1)[..., 0]
    hit = d * t_hit[..., None]
    positive = np.take_along_axis(d, face_axis[..., None], axis=-1)[..., 0] > 0
    normal = np.zeros_like(d)  # facing into the room
    for axis in range(3):
        on = face_axis == axis
        normal[..., axis] = np.where(on, np.where(positive, -1.0, 1.0), 0.0)
    x, y, z = hit[..., 0], hit[..., 1], hit[..., 2]
    floor = (face_axis == 2) & ~positive
    ceiling = (face_axis == 2) & positive
    wall = face_axis != 2

    # Albedos (linear RGB reflectance).
    wall_albedo = np.array([0.74, 0.68, 0.58])     # warm white paint
    ceiling_albedo = np.array([0.80, 0.80, 0.78])  # white paint
    wood_albedo = np.array([0.42, 0.27, 0.15])
    albedo = np.empty_like(d)
    albedo[...] = wall_albedo
    albedo[ceiling] = ceiling_albedo
    plank = np.floor(y / 0.15)  # 15 cm planks along X, each of its own tone
    plank_tone = 0.8 + 0.4 * ((np.sin(plank * 12.9898 + seed) * 43758.5453) % 1.0)
    height = width // 2
    floor_rows = (int(height * 0.55), height)  # the floor is below -9 deg everywhere
    grain = np.ones((height, width))
    grain[floor_rows[0]:] = 0.9 + 0.2 * noise_map(width, rng, 4.0, 3, stretch=(0.3, 3.0, 1.0),
                                                  row_range=floor_rows)
    albedo[floor] = (wood_albedo * (plank_tone * grain)[..., None])[floor]
    skirting = wall & (z < low[2] + 0.10)
    albedo[skirting] = np.array([0.70, 0.70, 0.68])
    door = (face_axis == 1) & ~positive & (x > 0.4) & (x < 1.3) & (z < 0.6)
    albedo[door] = wood_albedo * 0.7

    window_y = (-0.7, 0.7)
    window_z = (-0.4, 0.9)
    on_window_wall = (face_axis == 0) & positive
    in_opening = on_window_wall & (y > window_y[0]) & (y < window_y[1]) & \
        (z > window_z[0]) & (z < window_z[1])
    # Frame and mullions, 4 cm: lit like the wall.
    frame = in_opening & ((np.abs(y) < 0.025) | (np.abs(z - 0.25) < 0.025)
                          | (y - window_y[0] < 0.04) | (window_y[1] - y < 0.04)
                          | (z - window_z[0] < 0.04) | (window_z[1] - z < 0.04))
    glass = in_opening & ~frame
    albedo[frame] = np.array([0.75, 0.75, 0.75])

    # Lamps: pendant bulbs 30 cm under the ceiling.
    lamp_count = 3
    lamp_positions = np.array([[1.3, 0.9, 0.9], [-1.2, -0.8, 0.9], [0.3, -1.5, 0.9]])
    lamp_positions[:, :2] += rng.uniform(-0.25, 0.25, (lamp_count, 2))
    lamp_radius_m = 0.05
    lamp_luminance = rng.uniform(2.5e4, 4.5e4, lamp_count)   # cd/m^2, a frosted bulb
    lamp_cct = rng.uniform(2700.0, 3300.0, lamp_count)
    lamp_intensity = lamp_luminance * np.pi * lamp_radius_m**2  # cd, isotropic

    window_luminance = 2500.0  # cd/m^2, mean of what the opening shows
    window_area = (window_y[1] - window_y[0]) * (window_z[1] - window_z[0])
    window_centre = np.array([high[0], 0.0, 0.5 * (window_z[0] + window_z[1])])
    window_normal = np.array([-1.0, 0.0, 0.0])
    sky_rgb = daylight_rgb(9500.0)

    irradiance = np.zeros_like(d)  # lux per channel (unit-luminance colours)
    for position, intensity, cct in zip(lamp_positions, lamp_intensity, lamp_cct):
        to_lamp = position - hit
        r2 = (to_lamp**2).sum(-1)
        cos_surface = np.maximum((to_lamp * normal).sum(-1) / np.sqrt(r2), 0.0)
        irradiance += (intensity * cos_surface / r2)[..., None] * lamp_rgb(cct)
    to_window = window_centre - hit
    r2 = np.maximum((to_window**2).sum(-1), window_area)  # a point is too near the opening
    r = np.sqrt(r2)
    cos_surface = np.maximum((to_window * normal).sum(-1) / r, 0.0)
    cos_window = np.maximum(-(to_window @ window_normal) / r, 0.0)
    irradiance += (window_luminance * window_area * cos_window * cos_surface / r2)[..., None] \
        * sky_rgb
    # Interreflections: an integrating sphere of the room's area and mean
    # albedo, E = flux * rho / (area * (1 - rho)).
    sizes = high - low
    room_area = 2.0 * (sizes[0] * sizes[1] + sizes[1] * sizes[2] + sizes[0] * sizes[2])
    mean_albedo = 0.6
    flux_rgb = (4.0 * np.pi * lamp_intensity[:, None] * lamp_rgb(lamp_cct)).sum(0) \
        + np.pi * window_luminance * window_area * sky_rgb
    irradiance += flux_rgb * mean_albedo / (room_area * (1.0 - mean_albedo))
    rgb = albedo * irradiance / np.pi

    # What the window shows: sky brightening towards the horizon over a band
    # of trees (distant foliage lit by the same sky, 7% of its luminance).
    e = elevation_deg(d)
    treeline = skyline_profile(column_azimuths(width), rng, 1.0, 5.0)[None, :]
    sky_level = window_luminance * (0.75 + 0.5 * np.exp(-np.maximum(e, 0.0) / 12.0))
    outside = sky_level[..., None] * sky_rgb
    trees = (e < treeline)
    window_rows = (int(height * 0.40), int(height * 0.55))  # the window spans -7..16 deg
    foliage = np.ones((height, width))
    foliage[window_rows[0]:window_rows[1]] = 0.7 + 0.6 * noise_map(width, rng, 16.0, 2,
                                                                   row_range=window_rows)
    tree_rgb = np.array([0.06, 0.08, 0.04]) * window_luminance * foliage[..., None]
    outside = np.where(trees[..., None], tree_rgb, outside)
    rgb = np.where(glass[..., None], outside, rgb)

    for position, lamp_l, cct in zip(lamp_positions, lamp_luminance, lamp_cct):
        distance = np.linalg.norm(position)
        radius_deg = math.degrees(math.asin(lamp_radius_m / distance))
        cover = soft_inside(radius_deg - angle_to_deg(d, position / distance), pixel_deg)
        rgb = rgb * (1.0 - cover[..., None]) + cover[..., None] * lamp_l * lamp_rgb(cct)
    return make_ugly(rgb, seed, ceiling=CLIP_CEILING), None, "interior"


# ---- a studio ----------------------------------------------------------------


def studio_softboxes_cyclorama(seed=0, width=1024):
    """A photo studio: a black room (0.3% of the key softbox's luminance
    above the horizon, rigging overhead), a white floor 12 m across under the
    camera (1.6 m up) lit by the boxes with the inverse-square law, darker
    studio floor beyond, and three or four large rectangular softboxes aimed
    at the camera, 2.6-3.0 m away at 14-48 deg of elevation, 12-30 deg wide,
    5400-6000 K, with a hotter centre and a dark rim, on thin stands.
    Uncalibrated."""
    rng = np.random.default_rng(seed)
    d = pixel_directions(width)
    pixel_deg = 360.0 / width
    e = elevation_deg(d)
    camera_height_m = 1.6
    key_luminance = 60.0
    base_azimuth = rng.uniform(0.0, 360.0)
    # (azimuth offset, elevation, distance m, width m, height m, luminance, K)
    boxes = [(40.0, 32.0, 2.8, 1.4, 1.0, key_luminance, 5600.0),
             (165.0, 18.0, 3.0, 1.0, 1.0, 0.45 * key_luminance, 6000.0),
             (285.0, 14.0, 2.6, 0.6, 1.8, 0.7 * key_luminance, 5400.0)]
    if rng.random() < 0.5:
        boxes.append((100.0, 48.0, 2.8, 1.2, 0.8, 0.5 * key_luminance, 5800.0))

    # The room: near black, a faint gradient, rigging bars overhead.
    surround = 0.003 * key_luminance * (0.8 + 0.4 * noise_map(width, rng, 3.0, 3))
    rigging = (np.abs(np.sin(np.radians(column_azimuths(width)) * 18.0)) < 0.04)[None, :] \
        & (e > 55.0)
    surround = np.where(rigging, surround * 0.3, surround)
    rgb = surround[..., None] * daylight_rgb(5500.0)

    # The floor (the plane z = -camera_height) lit by every box.
    below = d[..., 2] < -1e-6
    with np.errstate(divide="ignore"):
        t_floor = np.where(below, camera_height_m / -np.minimum(d[..., 2], -1e-6), np.inf)
    floor_point = d * np.where(below, t_floor, 0.0)[..., None]
    radius_on_floor = np.hypot(floor_point[..., 0], floor_point[..., 1])
    white = soft_inside(6.0 - radius_on_floor, 0.05)
    floor_albedo = 0.85 * white + 0.05 * (1.0 - white)
    floor_irradiance = np.zeros_like(d)
    placed = []
    for offset, box_e, distance, box_w, box_h, box_l, cct in boxes:
        centre = distance * direction(box_e, base_azimuth + offset)
        facing = -centre / distance  # aimed at the camera
        side = np.cross(facing, [0.0, 0.0, 1.0])
        side /= np.linalg.norm(side)
        up = np.cross(side, facing)
        placed.append((centre, facing, side, up))
        # A Lambertian rectangle seen from the floor as a point source.
        to_box = centre - floor_point
        r2 = np.maximum((to_box**2).sum(-1), 0.25)
        r = np.sqrt(r2)
        cos_floor = np.maximum(to_box[..., 2] / r, 0.0)
        cos_box = np.maximum(-(to_box @ facing) / r, 0.0)
        floor_irradiance += (box_l * box_w * box_h * cos_box * cos_floor / r2)[..., None] \
            * daylight_rgb(cct)
    rgb = np.where(below[..., None], floor_albedo[..., None] * floor_irradiance / np.pi, rgb)

    for offset, box_e, distance, *_ in boxes:
        # The stand: a 4 cm pole from its foot on the floor up to the box's
        # centre, behind the box and in front of the floor beyond its foot.
        reach = distance * math.cos(math.radians(box_e))
        foot_e = -math.degrees(math.atan2(camera_height_m, reach))
        off_axis = np.abs(azimuth_difference_deg(column_azimuths(width),
                                                 base_azimuth + offset))[None, :]
        pole = soft_inside(math.degrees(math.atan2(0.02, reach)) - off_axis, pixel_deg) \
            * ((e < box_e) & (e > foot_e))
        rgb = rgb * (1.0 - pole[..., None]) + pole[..., None] * 0.002 * key_luminance
    for (offset, box_e, distance, box_w, box_h, box_l, cct), (centre, facing, side, up) \
            in zip(boxes, placed):
        # Where each camera ray meets the box's plane; nearer than the floor.
        denominator = d @ facing
        with np.errstate(divide="ignore", invalid="ignore"):
            t_box = (centre @ facing) / denominator
        point = d * t_box[..., None] - centre
        along_side, along_up = point @ side, point @ up
        to_edge = np.minimum(0.5 * box_w - np.abs(along_side), 0.5 * box_h - np.abs(along_up))
        inside = soft_inside(to_edge, math.radians(pixel_deg) * distance)
        inside = np.where((denominator < 0) & (t_box < t_floor), inside, 0.0)
        # Diffusion fabric: a hot centre, a dark 4 cm rim where the frame is.
        rho2 = (2 * along_side / box_w)**2 + (2 * along_up / box_h)**2
        face = box_l * (0.8 + 0.25 * np.exp(-rho2 * 1.5))
        face = np.where(to_edge < 0.04, 0.02 * box_l, face)
        rgb = rgb * (1.0 - inside[..., None]) + (inside * face)[..., None] * daylight_rgb(cct)
    return make_ugly(rgb, seed), None, "studio"


# ---- daylight skies from the library's CIE renderer --------------------------


def _rendered_sky(width, include_sun, **options):
    """(sky luminance, sun luminance, info): the library's CIE sky in cd/m^2
    split into its sky part and the sun disc's share, so each can be
    coloured apart."""
    with_sun, info = native.render_sky(width=width, include_sun=bool(include_sun), **options)
    rendered = with_sun.to_array()[..., 1].astype(np.float64)
    if not include_sun:
        return rendered, np.zeros_like(rendered), info
    sky_only, _ = native.render_sky(width=width, include_sun=False, **options)
    sky = sky_only.to_array()[..., 1].astype(np.float64)
    return sky, np.maximum(rendered - sky, 0.0), info


def clear_sky_temperature(d, sun):
    """Colour temperature (K) over a clear daylight sky: deep blue (11000 K)
    away from the sun, whiter towards the horizon (aerosol, multiple
    scattering) and in the aureole round the sun; blended in mired, as
    colour mixes nearly linearly in reciprocal temperature."""
    e = np.maximum(elevation_deg(d), 0.0)
    mired = 1e6 / 11000.0 + (1e6 / 7000.0 - 1e6 / 11000.0) * np.exp(-e / 10.0)
    return 1e6 / (mired + (1e6 / 5800.0 - mired) * np.exp(-angle_to_deg(d, sun) / 8.0))


def overcast_sky_temperature(d, sun):
    """An overcast sky's grey: 7200 K overhead to 6600 K at the horizon."""
    e = np.maximum(elevation_deg(d), 0.0)
    return 1e6 / (1e6 / 7200.0 + (1e6 / 6600.0 - 1e6 / 7200.0) * np.exp(-e / 10.0))


def evening_sky_temperature(d, sun):
    """A sunset sky: blue (12000 K) overhead, whiter low opposite the sun,
    orange (2600 K) along the horizon on the sun's side and 2400 K round
    the sun itself."""
    e = np.maximum(elevation_deg(d), 0.0)
    sun_azimuth = math.degrees(math.atan2(sun[0], sun[1]))
    towards_sun = np.exp(-np.abs(azimuth_difference_deg(column_azimuths(d.shape[1]),
                                                        sun_azimuth)) / 60.0)[None, :]
    mired = 1e6 / 12000.0 + (1e6 / 6500.0 - 1e6 / 12000.0) * np.exp(-e / 15.0)
    mired = mired + (1e6 / 2600.0 - mired) * towards_sun * np.exp(-e / 9.0)
    mired = mired + (1e6 / 2400.0 - mired) * np.exp(-angle_to_deg(d, sun) / 4.0)
    return 1e6 / mired


def _ground(d, rng, ground_luminance, horizon_sky_nits, skyline_low, skyline_high):
    """(rgb, trees, tree_rgb): the land below the horizon, grey gravel and
    grass at the renderer's ground luminance with texture (mean kept), and
    a ragged treeline up to a few degrees, dark foliage lit by the sky."""
    height, width = d.shape[:2]
    horizon = height // 2
    texture = 0.6 + 0.8 * noise_map(width, rng, 8.0, 5, row_range=(horizon, height))
    grass = noise_map(width, rng, 3.0, 3, row_range=(horizon, height)) > 0.55
    tint = np.where(grass[..., None], np.array([0.85, 1.08, 0.62]), np.array([1.02, 1.0, 0.95]))
    tint = tint / luminance(tint)[..., None]
    rgb = np.zeros(d.shape)
    rgb[horizon:] = tint * (ground_luminance * texture)[..., None]
    # Foliage: a quarter of the sky's luminance at the horizon, green.
    treeline = skyline_profile(column_azimuths(width), rng, skyline_low, skyline_high)
    top_row = max(int(horizon - np.ceil(skyline_high / (180.0 / height))) - 1, 0)
    trees = np.zeros((height, width), bool)
    trees[top_row:horizon] = elevation_deg(d[top_row:horizon]) < treeline[None, :]
    foliage = np.zeros((height, width))
    foliage[top_row:horizon] = 0.25 * horizon_sky_nits * (
        0.6 + 0.8 * noise_map(width, rng, 24.0, 3, row_range=(top_row, horizon)))
    green = np.array([0.55, 0.75, 0.35])
    return rgb, trees, foliage[..., None] * (green / luminance(green))


def _cloud_field(d, rng, coverage, sun, keep_clear_deg=0.0, cover_sun_deg=0.0):
    """Cloud opacity 0..1 over the sky: fractal noise thresholded so that
    `coverage` of the solid angle above 5 deg is cloud, denser towards the
    horizon (clouds seen edge on); optionally kept away from the sun or
    forced over it."""
    width = d.shape[1]
    field = noise_map(width, rng, 2.0, 6, stretch=(1.0, 1.0, 2.2)) \
        + 0.12 * np.exp(-np.maximum(elevation_deg(d), 0.0) / 15.0)
    solid = np.broadcast_to(pixel_solid_angles(width)[:, None], field.shape)
    upper = elevation_deg(d) > 5.0
    values, weights = field[upper], solid[upper]
    order = np.argsort(values)
    cumulative = np.cumsum(weights[order]) / weights.sum()
    threshold = values[order][np.searchsorted(cumulative, 1.0 - coverage)]
    opacity = np.clip((field - threshold) / 0.08, 0.0, 1.0)
    to_sun = angle_to_deg(d, sun)
    if keep_clear_deg > 0:
        opacity *= np.clip((to_sun - keep_clear_deg) / 4.0, 0.0, 1.0)
    if cover_sun_deg > 0:
        opacity = np.maximum(opacity, np.clip((cover_sun_deg - to_sun) / 3.0, 0.0, 1.0))
    return opacity * (elevation_deg(d) > -0.5)


def _daylight_map(seed, width, cie_type, sun_elevation, condition, include_sun,
                  sun_cct=5500.0, cloud_coverage=0.0, hide_sun=False,
                  temperature=clear_sky_temperature, skyline=(1.0, 4.0), ground_albedo=0.15):
    """A coloured daylight panorama in cd/m^2 around the library's CIE sky."""
    rng = np.random.default_rng(seed)
    sun_azimuth = rng.uniform(0.0, 360.0)
    sky, sun_share, info = _rendered_sky(
        width, include_sun, cie_type=cie_type, sun_elevation_deg=sun_elevation,
        sun_azimuth_deg=sun_azimuth, condition=condition, ground_albedo=ground_albedo)
    d = pixel_directions(width)
    sun = direction(sun_elevation, sun_azimuth)
    above = d[..., 2] >= 0.0
    rgb = coloured(sky, temperature(d, sun))
    if cloud_coverage > 0:
        opacity = _cloud_field(d, rng, cloud_coverage, sun,
                               keep_clear_deg=0.0 if hide_sun else 8.0,
                               cover_sun_deg=6.0 if hide_sun else 0.0)
        # Cumulus in sunlight: about as bright as the sky's mean radiance
        # (E_sky,h / pi), grey bases to sunlit tops, brighter towards the
        # sun by forward scattering.
        mean_sky = info["daylight"]["e_sky_horizontal_lx"] / np.pi
        shade = 0.5 + 1.3 * noise_map(width, rng, 6.0, 4)
        forward = 1.0 + 3.0 * np.exp(-angle_to_deg(d, sun) / 12.0)
        cloud_rgb = (mean_sky * shade * forward)[..., None] * daylight_rgb(6500.0)
        rgb = rgb * (1.0 - opacity[..., None]) + cloud_rgb * opacity[..., None]
    rgb = rgb + sun_share[..., None] * daylight_rgb(sun_cct)
    near_horizon = np.median(sky[(elevation_deg(d) > 0) & (elevation_deg(d) < 5)])
    ground_rgb, trees, tree_rgb = _ground(d, rng, info["ground_luminance_nits"], near_horizon,
                                          *skyline)
    rgb = np.where(above[..., None], rgb, ground_rgb)
    # The trees stand in front of the sky, not of the sun's disc.
    trees &= sun_share <= 0
    rgb = np.where(trees[..., None], tree_rgb, rgb)
    return rgb.astype(np.float32), info


def cie_clear_with_sun(seed=0, width=1024):
    """CIE standard clear sky (type 12), IES clear levels, the sun 40 deg high
    at a random azimuth with its disc (5500 K, ~1.4e9 cd/m^2). Calibrated in
    cd/m^2, kept in floats (the sun is beyond the half range)."""
    rgb, _ = _daylight_map(seed, width, 12, 40.0, "clear", True)
    return make_ugly(rgb, seed), 1.0, "daylight_sun"


def cie_clear_with_sun_clipped(seed=0, width=1024):
    """The clear sky of cie_clear_with_sun as an uncalibrated photograph
    would hold it: scaled by an unknown exposure (the sky ~2-5 units) and
    the sun clipped at 32000, as in Blender's sunrise and city maps."""
    rgb, _ = _daylight_map(seed, width, 12, 40.0, "clear", True)
    exposure = 4e-4 * np.random.default_rng(seed + 1).uniform(0.7, 1.4)
    return make_ugly(rgb * exposure, seed, ceiling=CLIP_CEILING), None, "daylight_sun"


def cie_clear_no_sun(seed=0, width=1024):
    """The clear sky of cie_clear_with_sun without its disc (out of the map,
    or painted out): the aureole is there, the sun is not."""
    rgb, _ = _daylight_map(seed, width, 12, 40.0, "clear", False)
    return make_ugly(rgb, seed), 1.0, "daylight_no_sun"


def cie_partly_cloudy_with_sun(seed=0, width=1024):
    """CIE type 8 (partly cloudy, the sun's surround bright), IES partly
    cloudy levels, sun 40 deg with its disc, cumulus over 30% of the sky
    kept off the sun."""
    rgb, _ = _daylight_map(seed, width, 8, 40.0, "partly_cloudy", True, cloud_coverage=0.30)
    return make_ugly(rgb, seed), 1.0, "daylight_sun"


def cie_partly_cloudy_no_sun(seed=0, width=1024):
    """CIE type 7 partly cloudy, sun 40 deg hidden behind a cloud (no disc; the
    cloud over it is bright by forward scattering), 35% cloud cover."""
    rgb, _ = _daylight_map(seed, width, 7, 40.0, "partly_cloudy", False, cloud_coverage=0.35,
                           hide_sun=True)
    return make_ugly(rgb, seed), 1.0, "daylight_no_sun"


def cie_overcast(seed=0, width=1024):
    """CIE type 1 (overcast), IES overcast levels for a sun 40 deg behind the
    clouds: a grey 6600-7200 K sky with faint cloud texture (+-10%),
    no sun."""
    rgb, _ = _daylight_map(seed, width, 1, 40.0, "overcast", False,
                           temperature=overcast_sky_temperature)
    d = pixel_directions(width)
    texture = 0.9 + 0.2 * noise_map(width, np.random.default_rng(seed + 3), 3.0, 5,
                                    stretch=(1.0, 1.0, 2.0))
    rgb = np.where((d[..., 2] > 0.0)[..., None], rgb * texture[..., None], rgb)
    return make_ugly(rgb, seed), 1.0, "daylight_no_sun"


def sunset_reddened_sun_2deg(seed=0, width=1024):
    """A clear evening (CIE type 13, polluted clear sky, IES clear levels) with
    the sun's centre 2 deg above the horizon: its disc reddened by the air
    mass to 2150 K at the luminance the renderer gives it, the sky orange
    near the horizon at the sun, whiter opposite and blue overhead, a low
    treeline kept below the sun."""
    rgb, _ = _daylight_map(seed, width, 13, 2.0, "clear", True, sun_cct=2150.0,
                           temperature=evening_sky_temperature, skyline=(0.2, 1.2),
                           ground_albedo=0.15)
    return make_ugly(rgb, seed), 1.0, "twilight"


# ---- night -------------------------------------------------------------------


def _night_sky(d, rng, zenith_nits, glow_nits, town_azimuth, zenith_cct=4300.0,
               glow_cct=2300.0, stars=150):
    """A light-polluted night sky (cd/m^2): zenith_nits overhead rising to
    glow_nits at the horizon over the town, sodium-orange (glow_cct) low and
    more neutral (zenith_cct) high, with faint stars of one pixel."""
    e = np.maximum(elevation_deg(d), 0.0)
    width = d.shape[1]
    town = np.exp(-0.5 * (azimuth_difference_deg(column_azimuths(width), town_azimuth)
                          / 50.0)**2)[None, :]
    glow = np.exp(-e / 9.0) * (0.35 + 0.65 * town)
    lum = zenith_nits + (glow_nits - zenith_nits) * glow
    lum = lum * (0.92 + 0.16 * noise_map(width, rng, 4.0, 4))  # thin haze
    mired = 1e6 / zenith_cct + (1e6 / glow_cct - 1e6 / zenith_cct) * glow
    rgb = lamp_rgb(1e6 / mired) * lum[..., None]
    height, width = lum.shape
    rows = rng.integers(0, int(height * 0.4), stars)
    cols = rng.integers(0, width, stars)
    star_lum = zenith_nits * rng.uniform(1.0, 8.0, stars)
    rgb[rows, cols] += star_lum[:, None] * daylight_rgb(rng.uniform(5000, 12000, stars))
    return rgb


def _skyline_with_windows(d, rng, rgb, low_deg, high_deg, silhouette_nits, windows):
    """Dark buildings along the horizon with a few lit windows (warm, 5-30
    cd/m^2 over a window, averaged into their pixel)."""
    e = elevation_deg(d)
    roofs = skyline_profile(column_azimuths(d.shape[1]), rng, low_deg, high_deg, features=60)
    buildings = (e >= 0.0) & (e < roofs[None, :])
    rgb = np.where(buildings[..., None], silhouette_nits * lamp_rgb(3000.0), rgb)
    height, width = e.shape
    horizon_row = height // 2
    for _ in range(windows):
        col = rng.integers(0, width)
        top = roofs[col]
        rows_up = int(top / (180.0 / height))
        if rows_up < 1:
            continue
        row = horizon_row - 1 - rng.integers(0, rows_up)
        rgb[row, col] = rng.uniform(0.5, 3.0) * lamp_rgb(rng.uniform(2700.0, 3500.0))
    return rgb


def _street_lamp(d, rgb, lamp_elevation, lamp_azimuth, radius_deg, lamp_nits, cct, pixel_deg):
    """A luminaire's disc with the glare a lens spreads round it: a halo
    falling as 1/angle^2 from 2e-4 of the disc's luminance at its edge,
    fading out over a few degrees."""
    to_lamp = angle_to_deg(d, direction(lamp_elevation, lamp_azimuth))
    cover = soft_inside(radius_deg - to_lamp, pixel_deg)
    halo = lamp_nits * 2e-4 * (radius_deg / np.maximum(to_lamp, radius_deg))**2 \
        * np.exp(-to_lamp / 4.0)
    colour = lamp_rgb(cct)
    return rgb * (1.0 - cover[..., None]) + (cover * lamp_nits + halo)[..., None] * colour


def night_street_lamp(seed=0, width=1024):
    """A street at night, calibrated in cd/m^2 (nits_per_unit 1): zenith
    ~0.01 cd/m^2 rising to ~0.3 in an orange glow over the town, faint stars,
    dark buildings at the horizon with a few lit windows, dark asphalt lit
    in a pool round the lamp's foot, and one sodium street lamp (2050 K,
    2.2e4 cd/m^2, a disc 1 deg across, its red channel within the half
    range) 35 m away on a 6 m pole, 7 deg high."""
    rng = np.random.default_rng(seed)
    d = pixel_directions(width)
    pixel_deg = 360.0 / width
    lamp_azimuth = rng.uniform(0.0, 360.0)
    town_azimuth = lamp_azimuth + rng.uniform(60.0, 300.0)
    rgb = _night_sky(d, rng, zenith_nits=0.01, glow_nits=0.3, town_azimuth=town_azimuth)
    rgb = _skyline_with_windows(d, rng, rgb, 0.3, 3.0, 0.004, windows=25)

    camera_height_m, lamp_height_m, lamp_distance_m = 1.6, 6.0, 35.0
    lamp_position = lamp_distance_m * direction(0.0, lamp_azimuth)
    lamp_position[2] = lamp_height_m - camera_height_m
    lamp_elevation = math.degrees(math.atan2(lamp_position[2], lamp_distance_m))
    lamp_cct, lamp_nits = 2050.0, 2.2e4
    # Asphalt (albedo 0.08) under the lamp's downward light (3000 cd at the
    # nadir, cos-shaped, cut off at 75 deg) and a faint moon- and skylight.
    below = d[..., 2] < -1e-6
    with np.errstate(divide="ignore"):
        t_ground = np.where(below, camera_height_m / -d[..., 2], 0.0)
    ground = d * t_ground[..., None]
    to_lamp = lamp_position - ground
    r2 = (to_lamp**2).sum(-1)
    cos_nadir = np.clip(to_lamp[..., 2] / np.sqrt(r2), 0.0, 1.0)
    nadir_deg = np.degrees(np.arccos(cos_nadir))
    intensity = 3000.0 * cos_nadir * np.clip((75.0 - nadir_deg) / 10.0, 0.0, 1.0)
    asphalt = 0.08 * (0.7 + 0.6 * noise_map(width, rng, 24.0, 4))
    ground_nits = asphalt * (intensity * cos_nadir / r2 + 0.02) / np.pi
    rgb = np.where(below[..., None], ground_nits[..., None] * lamp_rgb(lamp_cct), rgb)

    # The pole, 16 cm thick: dark against the sky and the lit road.
    off_axis = np.abs(azimuth_difference_deg(column_azimuths(width), lamp_azimuth))[None, :]
    pole_half = math.degrees(math.atan2(0.08, lamp_distance_m))
    foot_e = -math.degrees(math.atan2(camera_height_m, lamp_distance_m))
    pole = soft_inside(pole_half - off_axis, pixel_deg) * \
        ((elevation_deg(d) > foot_e) & (elevation_deg(d) < lamp_elevation))
    rgb = rgb * (1.0 - pole[..., None]) + pole[..., None] * 0.003
    radius_deg = 0.5
    rgb = _street_lamp(d, rgb, lamp_elevation, lamp_azimuth, radius_deg, lamp_nits,
                       lamp_cct, pixel_deg)
    return make_ugly(rgb, seed), 1.0, "night"


def night_lamps_at_horizon_uncalibrated(seed=0, width=1024):
    """An uncalibrated night panorama (an unknown exposure: the zenith ~2
    units) with three lamps 100-250 m away and 3-6 m above the camera
    (0.7-3.4 deg of elevation), two sodium (2000-2100 K) and one LED
    (4000 K), clipped at 32000 as an exposure bracket too short for them
    leaves them; a less orange sky than a town's, dark fields below."""
    rng = np.random.default_rng(seed)
    d = pixel_directions(width)
    pixel_deg = 360.0 / width
    rgb = _night_sky(d, rng, zenith_nits=0.02, glow_nits=0.4,
                     town_azimuth=rng.uniform(0.0, 360.0), zenith_cct=5500.0, glow_cct=2700.0)
    rgb = _skyline_with_windows(d, rng, rgb, 0.1, 1.2, 0.006, windows=10)
    below = d[..., 2] < 0.0
    field = 0.004 * (0.5 + noise_map(width, rng, 16.0, 4))
    rgb = np.where(below[..., None], field[..., None] * lamp_rgb(2400.0), rgb)
    azimuths = rng.uniform(0.0, 360.0) + np.array([0.0, 110.0, 230.0]) + rng.uniform(-20, 20, 3)
    for lamp_azimuth, cct, distance in zip(azimuths, (2000.0, 2100.0, 4000.0),
                                           rng.uniform(100.0, 250.0, 3)):
        lamp_elevation = math.degrees(math.atan2(rng.uniform(3.0, 6.0), distance))
        radius_deg = max(math.degrees(math.atan2(0.35, distance)) * 1.5, 0.25)
        rgb = _street_lamp(d, rgb, lamp_elevation, lamp_azimuth, radius_deg,
                           rng.uniform(2e4, 6e4), cct, pixel_deg)
    exposure = 100.0 * rng.uniform(0.7, 1.5)
    return make_ugly(rgb * exposure, seed, ceiling=CLIP_CEILING), None, "night"


ALL = [
    ("room_with_ceiling_lamps_and_window", room_with_ceiling_lamps_and_window),
    ("studio_softboxes_cyclorama", studio_softboxes_cyclorama),
    ("cie_clear_with_sun", cie_clear_with_sun),
    ("cie_clear_with_sun_clipped", cie_clear_with_sun_clipped),
    ("cie_clear_no_sun", cie_clear_no_sun),
    ("cie_partly_cloudy_with_sun", cie_partly_cloudy_with_sun),
    ("cie_partly_cloudy_no_sun", cie_partly_cloudy_no_sun),
    ("cie_overcast", cie_overcast),
    ("sunset_reddened_sun_2deg", sunset_reddened_sun_2deg),
    ("night_street_lamp", night_street_lamp),
    ("night_lamps_at_horizon_uncalibrated", night_lamps_at_horizon_uncalibrated),
]


# ---- files -------------------------------------------------------------------


def write_exr(path, rgb, nits_per_unit=None):
    """Write an RGB OpenEXR (zip, lossless: the damage is already in the
    pixels) in half floats when every value fits, else in floats, with
    whiteLuminance = nits_per_unit when calibrated (the attribute Sunlit
    reads the scale from)."""
    import OpenImageIO as oiio
    rgb = np.ascontiguousarray(rgb, dtype=np.float32)
    fits_half = bool(np.all(np.abs(rgb[np.isfinite(rgb)]) <= HALF_MAX))
    spec = oiio.ImageSpec(rgb.shape[1], rgb.shape[0], 3, oiio.HALF if fits_half else oiio.FLOAT)
    spec.channelnames = ("R", "G", "B")
    spec.attribute("compression", "zip")
    if nits_per_unit is not None:
        spec.attribute("whiteLuminance", float(nits_per_unit))
    out = oiio.ImageOutput.create(path)
    if out is None or not out.open(path, spec):
        raise OSError("cannot write %s: %s" % (path, oiio.geterror()))
    ok = out.write_image(rgb)
    out.close()
    if not ok:
        raise OSError("cannot write %s: %s" % (path, out.geterror()))


def tone_map(rgb):
    """8-bit sRGB for a person to look at: the exposure puts the
    solid-angle-weighted 90th percentile of luminance at 0.6 (so a
    studio's black and a night sky stay dark beside what is lit), Reinhard's
    curve with its white at the brightest 0.1% of pixels, colour kept by scaling
    RGB with luminance."""
    rgb = np.nan_to_num(np.maximum(np.asarray(rgb, np.float64), 0.0))
    y = luminance(rgb)
    weights = np.broadcast_to(pixel_solid_angles(rgb.shape[1])[:, None], y.shape).ravel()
    order = np.argsort(y.ravel())
    cumulative = np.cumsum(weights[order]) / weights.sum()

    def percentile(fraction):
        return y.ravel()[order][min(np.searchsorted(cumulative, fraction), y.size - 1)]

    scaled = y * (0.6 / max(percentile(0.90), 1e-12))
    white = max(scaled.ravel()[order][-max(y.size // 1000, 1)], 1.0)
    mapped = scaled * (1.0 + scaled / white**2) / (1.0 + scaled)
    display = np.clip(rgb * (mapped / np.maximum(y, 1e-12))[..., None], 0.0, 1.0)
    srgb = np.where(display <= 0.0031308, 12.92 * display,
                    1.055 * display ** (1.0 / 2.4) - 0.055)
    return (srgb * 255.0 + 0.5).astype(np.uint8)


def _write_png(path, pixels):
    import OpenImageIO as oiio
    spec = oiio.ImageSpec(pixels.shape[1], pixels.shape[0], pixels.shape[2], oiio.UINT8)
    out = oiio.ImageOutput.create(path)
    if out is None or not out.open(path, spec):
        raise OSError("cannot write %s: %s" % (path, oiio.geterror()))
    out.write_image(np.ascontiguousarray(pixels))
    out.close()


def write_contact_sheet(path, entries, thumb_width=512, columns=2):
    """A PNG of every (label, rgb) as a tone-mapped thumbnail under its label."""
    import OpenImageIO as oiio
    label_height, thumb_height = 22, thumb_width // 2
    rows = -(-len(entries) // columns)
    sheet = np.full((rows * (thumb_height + label_height), columns * thumb_width, 3), 32,
                    np.uint8)
    font = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
    for index, (label, rgb) in enumerate(entries):
        step = rgb.shape[1] // thumb_width
        small = rgb[:thumb_height * step, :thumb_width * step].reshape(
            thumb_height, step, thumb_width, step, 3).mean(axis=(1, 3))
        top = (index // columns) * (thumb_height + label_height)
        left = (index % columns) * thumb_width
        sheet[top + label_height:top + label_height + thumb_height,
              left:left + thumb_width] = tone_map(small)
        caption = oiio.ImageBuf(oiio.ImageSpec(thumb_width, label_height, 3, oiio.FLOAT))
        if os.path.exists(font):
            oiio.ImageBufAlgo.render_text(caption, 4, label_height - 6, label, 15, font,
                                          (1.0, 1.0, 1.0))
        text = np.asarray(caption.get_pixels(oiio.FLOAT)).reshape(label_height, thumb_width, 3)
        area = sheet[top:top + label_height, left:left + thumb_width]
        area[...] = np.maximum(area, (text * 255).astype(np.uint8))
    _write_png(path, sheet)


def main(argv):
    if len(argv) != 2:
        print("usage: %s OUT_DIR" % os.path.basename(argv[0]), file=sys.stderr)
        return 2
    folder = argv[1]
    os.makedirs(folder, exist_ok=True)
    entries = []
    for name, build in ALL:
        start = time.perf_counter()
        rgb, nits_per_unit, kind = build(seed=0)
        seconds = time.perf_counter() - start
        write_exr(os.path.join(folder, name + ".exr"), rgb, nits_per_unit)
        _write_png(os.path.join(folder, name + ".png"), tone_map(rgb))
        entries.append(("%s (%s)" % (name, kind), rgb))
        y = luminance(rgb)
        print("%-38s %-16s nits_per_unit %-5s %4dx%-4d Y %.3g..%.3g, negative channels in "
              "%.2f%% of pixels, built in %.2f s"
              % (name, kind, nits_per_unit, rgb.shape[1], rgb.shape[0], y.min(), y.max(),
                 100.0 * (rgb < 0).any(-1).mean(), seconds))
    write_contact_sheet(os.path.join(folder, "contact_sheet.png"), entries)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
