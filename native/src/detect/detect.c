/*
 * detect.c — bright-source detection and removal (the paper, section 2).
 *
 * The paper's three parameters: T1, the luminance above which a pixel may
 * seed a source; R, the largest angular radius of a bright region; T3, the
 * least luminance of a pixel that belongs to a source. T1 and T3 are
 * relative to the mean luminance of the 45 x 45 degree segment of the upper
 * hemisphere that holds the pixel, so one set of factors serves maps of any
 * exposure. A region is every pixel above T3 within R of its seed, the
 * seed being the brightest pixel above T1 not yet taken; a bright pixel
 * farther than R from every earlier seed starts another source.
 *
 * The region's pixels are replaced in the residual map (zero, as in the
 * paper, or a fill from the surrounding sky) and the source takes exactly
 * the difference, so residual + sources = original, pixel by pixel.
 */
#include "detect.h"

#include <float.h>
#include <stdlib.h>
#include <string.h>

void sunlit_detect_params_init(sunlit_detect_params *params)
{
    if (!params)
        return;
    memset(params, 0, sizeof *params);
    params->size = sizeof *params;
    /* The paper leaves the factors to the user. A physical sun is 1e5 times
     * its sky, and even a clipped one is hundreds of times its segment's
     * mean, while sky gradients and bright clouds stay within ~10x of it:
     * 30 separates the two on every map of docs/detection.md. */
    params->t1_factor = 30.0;
    /* 3x the segment mean keeps the sun's halo (the blurred, circumsolar part
     * that holds a sizeable share of a clipped sun's energy) and leaves the
     * bright sky around it. */
    params->t3_factor = 3.0;
    /* Large enough for the glare of a clipped sun at 1K (several pixels of
     * 0.35 deg) and the solar aureole, small enough that two lamps of an
     * interior stay two sources. */
    params->radius_deg = 6.0;
    /* A sun, even clipped, or a lamp is 200 to 25000 times the mean of the
     * upper hemisphere on Blender's bundled maps; bright sky seen from under
     * a roof is about 50 times. */
    params->hemisphere_factor = 100.0;
    params->min_seed_luminance = 0.0;
    params->max_sources = 16;
    params->fill = SUNLIT_FILL_SURROUND;
    params->clip_tolerance = 0.1;
}

static sunlit_status validate_params(const sunlit_detect_params *p)
{
    if (!(isfinite(p->t1_factor) && p->t1_factor > 0.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "t1_factor %g: must be > 0",
                            p->t1_factor);
    if (!(isfinite(p->t3_factor) && p->t3_factor > 0.0 && p->t3_factor <= p->t1_factor))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "t3_factor %g: must be > 0 and no more than t1_factor %g",
                            p->t3_factor, p->t1_factor);
    if (!(isfinite(p->radius_deg) && p->radius_deg > 0.0 && p->radius_deg <= 90.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "radius_deg %g: must be in (0, 90] degrees", p->radius_deg);
    if (!(isfinite(p->hemisphere_factor) && p->hemisphere_factor >= 0.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "hemisphere_factor %g: must be >= 0",
                            p->hemisphere_factor);
    if (!(isfinite(p->min_seed_luminance) && p->min_seed_luminance >= 0.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "min_seed_luminance %g: must be >= 0",
                            p->min_seed_luminance);
    if (p->max_sources < 0 || p->max_sources > 254)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "max_sources %d: must be in [0, 254]", p->max_sources);
    if (p->fill != SUNLIT_FILL_ZERO && p->fill != SUNLIT_FILL_SURROUND)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "fill mode %d is unknown",
                            (int)p->fill);
    if (!(isfinite(p->clip_tolerance) && p->clip_tolerance >= 0.0 && p->clip_tolerance < 1.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "clip_tolerance %g: must be in [0, 1)", p->clip_tolerance);
    return SUNLIT_OK;
}

sunlit_status sunlit_detect_params_validate(const sunlit_detect_params *params)
{
    sunlit_detect_params p;
    sunlit_detect_params_init(&p);
    sunlit_status status =
        SUNLIT__STRUCT_IN(sunlit_detect_params, &p, params, "sunlit_detect_params_validate");
    return status == SUNLIT_OK ? validate_params(&p) : status;
}

/* ---- per-row geometry ---------------------------------------------------- */

typedef struct row_geometry {
    double sin_e, cos_e;        /* of the row centre's elevation */
    double solid_angle;         /* of one pixel, sr */
    double projected_h;         /* of one pixel: int cos(theta) dw above the horizon */
} row_geometry;

static row_geometry *make_rows(int width, int height)
{
    row_geometry *rows = sunlit__alloc_array((size_t)height, sizeof *rows, "row geometry");
    if (!rows)
        return NULL;
    for (int r = 0; r < height; ++r) {
        double e = sunlit__row_centre_elevation(height, r);
        rows[r].sin_e = sin(e);
        rows[r].cos_e = cos(e);
        rows[r].solid_angle = sunlit_equirect_pixel_solid_angle(width, height, r);
        rows[r].projected_h = sunlit__pixel_projected_solid_angle_h(width, height, r);
    }
    return rows;
}

static void pixel_direction(int width, int row, const row_geometry *g, int column, double d[3])
{
    double phi = 2.0 * SUNLIT__PI * (0.5 - (column + 0.5) / width);
    d[0] = g[row].cos_e * cos(phi);
    d[1] = g[row].cos_e * sin(phi);
    d[2] = g[row].sin_e;
}

/* ---- candidate seeds ----------------------------------------------------- */

typedef struct candidate {
    double luminance;
    int64_t index;
} candidate;

static int by_luminance_descending(const void *a, const void *b)
{
    const candidate *x = a, *y = b;
    if (x->luminance != y->luminance)
        return x->luminance < y->luminance ? 1 : -1;
    return x->index < y->index ? -1 : (x->index > y->index);
}

static sunlit_status push_pixel(sunlit__region *region, int64_t index)
{
    if (region->count == region->capacity) {
        int64_t capacity = region->capacity ? region->capacity * 2 : 64;
        int64_t *grown = realloc(region->pixels, (size_t)capacity * sizeof *grown);
        if (!grown)
            return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY, "out of memory for a region");
        region->pixels = grown;
        region->capacity = capacity;
    }
    region->pixels[region->count++] = index;
    return SUNLIT_OK;
}

/* Segment means of luminance, weighted by solid angle, over valid pixels of
 * the upper hemisphere, from the map's per-row sector sums (detect.h). */
void sunlit__segment_means(const sunlit__image_stats *stats, double means[SUNLIT__SEGMENTS],
                           double *hemisphere_mean)
{
    double sum[SUNLIT__SEGMENTS] = {0}, weight[SUNLIT__SEGMENTS] = {0};
    int width = stats->width, rows = stats->upper_rows;
    for (int r = 0; r < rows; ++r) {
        int base = sunlit__segment_of(width, stats->height, r, 0);
        double solid_angle = sunlit_equirect_pixel_solid_angle(width, stats->height, r);
        for (int s = 0; s < SUNLIT__SEGMENT_SECTORS; ++s) {
            sum[base + s] += stats->rows[r].sector_sum[s] * solid_angle;
            weight[base + s] += (double)stats->rows[r].sector_valid[s] * solid_angle;
        }
    }
    double total = 0.0, total_weight = 0.0;
    for (int i = 0; i < SUNLIT__SEGMENTS; ++i) {
        means[i] = weight[i] > 0.0 ? sum[i] / weight[i] : 0.0;
        total += sum[i];
        total_weight += weight[i];
    }
    *hemisphere_mean = total_weight > 0.0 ? total / total_weight : 0.0;
}

/* ---- region growing ------------------------------------------------------ */

/* Take pixel (r, c) into `region` if it is free, within the cone (axis s,
 * cosine cos_radius) and either valid and brighter than `floor` or, with
 * `take_negative`, of negative luminance (the codec's ringing around the
 * source, docs/detection.md). Sets *taken. */
static sunlit_status take_pixel(const sunlit_image *map, const row_geometry *g,
                                sunlit__label_map *labels, uint8_t label,
                                sunlit__region *region, int r, int c, const double s[3],
                                double cos_radius, double floor, int take_negative, int *taken)
{
    int64_t index = (int64_t)r * map->width + c;
    *taken = 0;
    if (labels->label[index])
        return SUNLIT_OK;
    const float *p = map->rgb + (size_t)index * 3;
    double y = sunlit__valid_luminance(p);
    if (!(y > floor) &&
        !(take_negative && sunlit__classify_pixel(p) == SUNLIT__PIXEL_NEGATIVE))
        return SUNLIT_OK;
    double d[3];
    pixel_direction(map->width, r, g, c, d);
    if (d[0] * s[0] + d[1] * s[1] + d[2] * s[2] < cos_radius)
        return SUNLIT_OK;
    labels->label[index] = label;
    *taken = 1;
    return push_pixel(region, index);
}

/* Take every unassigned valid pixel above t3 within `radius` of the seed's
 * centre direction into `region`, every pixel of negative luminance there
 * (the ringing a lossy codec leaves around a bright disc: no light is
 * negative, so it is error of the source's own pixels), and the ring of
 * their neighbours, labelling them `label`. Rows are scanned over the band
 * of elevations the cone can reach; in each row only the columns the cone
 * can reach (all of them when the cone holds a pole). */
static sunlit_status grow_region(const sunlit_image *map, const row_geometry *g,
                                 sunlit__label_map *labels, uint8_t label, int64_t seed,
                                 double radius, double t3, sunlit__region *region)
{
    int width = map->width, height = map->height;
    int seed_row = (int)(seed / width), seed_column = (int)(seed % width);
    double s[3];
    pixel_direction(width, seed_row, g, seed_column, s);
    double cos_radius = cos(radius);
    double seed_elevation = sunlit__row_centre_elevation(height, seed_row);
    int first = (int)floor((0.5 - (seed_elevation + radius) / SUNLIT__PI) * height) - 1;
    int last = (int)ceil((0.5 - (seed_elevation - radius) / SUNLIT__PI) * height) + 1;
    if (first < 0)
        first = 0;
    if (last > labels->rows - 1)
        last = labels->rows - 1;
    /* The seed belongs first, unconditionally (t3 <= t1 < its luminance):
     * with R a fraction of a pixel the cone test below can reject the seed
     * itself (its dot product with itself rounds below cos R, or its row's
     * bound rounds above 1), which left an empty region. */
    labels->label[seed] = label;
    sunlit_status pushed = push_pixel(region, seed);
    if (pushed != SUNLIT_OK)
        return pushed;
    int taken;
    for (int r = first; r <= last; ++r) {
        /* cos(distance) = sin e sin e_s + cos e cos e_s cos(dphi) >= cos R
         * bounds |dphi| for this row's centre elevation. */
        double denominator = g[r].cos_e * g[seed_row].cos_e;
        int span;
        if (denominator <= 1e-12) {
            span = width; /* a pole row: every column is at the same distance */
        } else {
            double bound = (cos_radius - g[r].sin_e * g[seed_row].sin_e) / denominator;
            if (bound > 1.0)
                continue;
            if (bound <= -1.0)
                span = width;
            else
                span = (int)ceil(acos(bound) / (2.0 * SUNLIT__PI) * width) + 1;
        }
        int c0 = seed_column - span, c1 = seed_column + span;
        if (2 * span + 1 >= width) {
            c0 = 0;
            c1 = width - 1;
        }
        for (int cc = c0; cc <= c1; ++cc) {
            int c = ((cc % width) + width) % width;
            sunlit_status status =
                take_pixel(map, g, labels, label, region, r, c, s, cos_radius, t3, 1, &taken);
            if (status != SUNLIT_OK)
                return status;
        }
    }
    /* One ring of neighbours more: the antialiased or blurred rim of a disc
     * falls below T3 pixel by pixel yet belongs to the source. With the
     * surround fill a ring pixel of pure sky gives the source nothing. Any
     * valid pixel qualifies (floor -1: zero luminance included). */
    int64_t core = region->count;
    for (int64_t i = 0; i < core; ++i) {
        int row = (int)(region->pixels[i] / width), column = (int)(region->pixels[i] % width);
        for (int dr = -1; dr <= 1; ++dr) {
            int r = row + dr;
            if (r < 0 || r >= labels->rows)
                continue;
            for (int dc = -1; dc <= 1; ++dc) {
                int c = ((column + dc) % width + width) % width;
                sunlit_status status =
                    take_pixel(map, g, labels, label, region, r, c, s, cos_radius, -0.5, 0, &taken);
                if (status != SUNLIT_OK)
                    return status;
            }
        }
    }
    return SUNLIT_OK;
}

/* ---- the source of a region ---------------------------------------------- */

/* What the residual loses at a region pixel, per channel: the pixel as the
 * sums take it (clamped) less its fill, or for a pixel of negative
 * luminance (ringing) its stored value less the fill, signed. */
static void pixel_excess(const float *p, const float *fill, double excess[3])
{
    float v[3];
    if (sunlit__valid_rgb(p, v) < 0.0 && sunlit__classify_pixel(p) == SUNLIT__PIXEL_NEGATIVE)
        for (int k = 0; k < 3; ++k)
            v[k] = p[k];
    for (int k = 0; k < 3; ++k)
        excess[k] = (double)v[k] - (double)fill[k];
}

/* The angular radius (degrees) of the cap of solid angle omega:
 * omega = 2 pi (1 - cos r). */
static double cap_radius_deg(double omega)
{
    return acos(sunlit__clamp(1.0 - omega / (2.0 * SUNLIT__PI), -1.0, 1.0)) / SUNLIT__DEG;
}

/* Decide the residual's value at each of the region's pixels (its fill) and
 * total what the source takes. Fills are read from the map, never from
 * other fills, so the result does not depend on the order of the pixels. */
static sunlit_status remove_region(const sunlit_image *map, const row_geometry *g,
                                   const sunlit__label_map *labels, sunlit__region *region,
                                   sunlit_fill_mode fill_mode, double ceiling,
                                   double clip_tolerance, sunlit_source *source)
{
    int width = map->width;
    /* The sky around the region is estimated in both modes: the clipping
     * test compares the source with it. */
    double surround_sum = 0.0;
    sunlit_status filled = sunlit__region_fill(map, labels, region, fill_mode, &surround_sum);
    if (filled != SUNLIT_OK)
        return filled;
    const float *fills = region->fill;

    double irradiance[3] = {0, 0, 0}, horizontal = 0.0, solid_angle = 0.0, peak = 0.0;
    double weighted[3] = {0, 0, 0}, peak_excess = 0.0;
    int64_t plateau = 0;
    double plateau_energy = 0.0, total_energy = 0.0;
    for (int64_t i = 0; i < region->count; ++i) {
        int64_t index = region->pixels[i];
        int row = (int)(index / width), column = (int)(index % width);
        const float *p = map->rgb + (size_t)index * 3;
        const float *f = fills + i * 3;
        double excess[3];
        pixel_excess(p, f, excess);
        for (int k = 0; k < 3; ++k)
            irradiance[k] += excess[k] * g[row].solid_angle;
        double y_excess = sunlit__luminance_d(excess);
        if (y_excess > peak_excess)
            peak_excess = y_excess;
        horizontal += y_excess * g[row].projected_h;
        solid_angle += g[row].solid_angle;
        double d[3];
        pixel_direction(width, row, g, column, d);
        for (int k = 0; k < 3; ++k)
            weighted[k] += y_excess * g[row].solid_angle * d[k];
        double y = sunlit__valid_luminance(p);
        if (y < 0.0)
            continue; /* ringing: no part of the peak or the plateau */
        if (y > peak)
            peak = y;
        double energy = y * g[row].solid_angle;
        total_energy += energy;
        if (fmax(p[0], fmax(p[1], p[2])) >= (1.0 - clip_tolerance) * ceiling) {
            ++plateau;
            plateau_energy += energy;
        }
    }
    /* The measured core: the pixels whose excess is at least half the
     * region's peak excess (the full width at half maximum of the source's
     * profile, the usual measure of a blurred point's size). A lamp or a
     * sun blurred by the optics casts the shadow of that core, not of the
     * region, which also holds its faint halo. */
    double core_solid_angle = 0.0;
    for (int64_t i = 0; i < region->count && peak_excess > 0.0; ++i) {
        int row = (int)(region->pixels[i] / width);
        double excess[3];
        pixel_excess(map->rgb + (size_t)region->pixels[i] * 3, fills + i * 3, excess);
        if (sunlit__luminance_d(excess) >= 0.5 * peak_excess)
            core_solid_angle += g[row].solid_angle;
    }
    double surround = surround_sum / (double)region->count;

    double norm = sqrt(weighted[0] * weighted[0] + weighted[1] * weighted[1] +
                       weighted[2] * weighted[2]);
    sunlit_source_init(source);
    if (norm > 0.0) {
        for (int k = 0; k < 3; ++k)
            source->direction[k] = weighted[k] / norm;
    } else {
        /* All excess zero (the fill equals the pixels): the seed's centre. */
        int row = (int)(region->pixels[0] / width), column = (int)(region->pixels[0] % width);
        pixel_direction(width, row, g, column, source->direction);
    }
    sunlit_direction_to_elevation_azimuth(source->direction, &source->elevation_deg,
                                          &source->azimuth_deg);
    /* The disc of the same solid angle: omega = 2 pi (1 - cos r). */
    source->solid_angle_sr = solid_angle;
    source->angular_radius_deg = cap_radius_deg(solid_angle);
    source->region_radius_deg = source->angular_radius_deg;
    source->disc_radius_deg = cap_radius_deg(core_solid_angle);
    source->colour_plausible = sunlit__daylight_colour(irradiance, &source->colour_duv,
                                                       source->daylight_rgb);
    source->pixels = region->count;
    for (int k = 0; k < 3; ++k)
        source->irradiance_rgb[k] = irradiance[k];
    source->peak_luminance = peak;
    /* Clipping shows as a plateau at the ceiling holding much of the source;
     * but a real sun covering a few pixels of a 1K map looks the same, so
     * the magnitude decides. The solar disc (about 1.6e9 cd/m^2 at noon,
     * 4e8 at 8 degrees; IES Lighting Handbook) is 4e4-1e5 times the sky
     * around it, and still above 1e4 when a 1K pixel holds half of it;
     * the clipped suns of Blender's maps are 1700-2300 times their glow
     * (docs/detection.md). */
    source->clipped = plateau >= 2 && plateau_energy >= 0.4 * total_energy &&
                      surround > 0.0 && peak < 1e4 * surround;
    source->illuminance_h_lx = horizontal;
    return SUNLIT_OK;
}

/* In absolute units, a sun that carries at least half the IES clear-sky
 * direct normal illuminance for its elevation (Gillette 1984; module sky)
 * has not lost its energy to a clamp: clipping keeps only a small share of
 * a sun (1-10% on Blender's clipped maps, docs/detection.md). The plateau
 * test alone takes a low sun, a few times 1e4 of its bright circumsolar sky
 * on a few pixels of a 1K map, for a clamped one. */
static int carries_clear_sky_sun(const sunlit_image *map, const sunlit_source *sun)
{
    if (map->nits_source == SUNLIT_NITS_DEFAULT)
        return 0;
    sunlit_daylight daylight;
    sunlit_daylight_init(&daylight);
    if (sunlit_daylight_compute(sun->elevation_deg, 0, SUNLIT_SKY_CLEAR, &daylight) != SUNLIT_OK)
        return 0;
    double e_n = sunlit__luminance_d(sun->irradiance_rgb) * map->nits_per_unit;
    return daylight.e_direct_normal_lx > 0.0 && e_n >= 0.5 * daylight.e_direct_normal_lx;
}

/* ---- the whole detection ------------------------------------------------- */

void sunlit__free_regions(sunlit__region *regions, int count)
{
    if (!regions)
        return;
    for (int i = 0; i < count; ++i) {
        free(regions[i].pixels);
        free(regions[i].fill);
    }
    free(regions);
}

void sunlit_extraction_destroy(sunlit_extraction *extraction)
{
    if (!extraction)
        return;
    sunlit__free_regions(extraction->regions, extraction->source_count);
    free(extraction->sources);
    free(extraction);
}

typedef struct ordered {
    sunlit_source source;
    sunlit__region region;
} ordered;

static int ordered_descending(const void *a, const void *b)
{
    const ordered *x = a, *y = b;
    double ex = x->source.illuminance_normal_lx, ey = y->source.illuminance_normal_lx;
    if (ex != ey)
        return ex < ey ? 1 : -1;
    return x->region.pixels[0] < y->region.pixels[0] ? -1 : 1;
}

sunlit_status sunlit_detect(const sunlit_image *map, const sunlit_detect_params *params,
                            sunlit_extraction **out)
{
    if (!map || !out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_detect: NULL argument");
    sunlit_detect_params p;
    sunlit_detect_params_init(&p);
    sunlit_status status = SUNLIT_OK;
    if (params)
        status = SUNLIT__STRUCT_IN(sunlit_detect_params, &p, params, "sunlit_detect");
    if (status == SUNLIT_OK)
        status = validate_params(&p);
    if (status != SUNLIT_OK)
        return status;
    if (map->width < 4 || map->height < 2) {
        const char *what = map->height >= 2 ? "too narrow" : map->width >= 4 ? "too short"
                                                                             : "too small";
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "a map of %d x %d pixels is %s to be a panorama: detection "
                            "needs at least 4 x 2 (width x height)",
                            map->width, map->height, what);
    }

    int width = map->width, height = map->height;
    sunlit_extraction *ex = calloc(1, sizeof *ex);
    row_geometry *g = make_rows(width, height);
    /* Rows a region can reach: the upper hemisphere and R below it (plus the
     * rim of one pixel and rounding). */
    sunlit__label_map labels = {NULL, width, 0};
    int reach = (int)ceil(p.radius_deg / 180.0 * height) + 3;
    labels.rows = sunlit__upper_rows(height) + reach;
    if (labels.rows > height)
        labels.rows = height;
    labels.label = sunlit__calloc_array((size_t)labels.rows * (size_t)width, 1, "region labels");
    candidate *candidates = NULL;
    ordered *found = NULL;
    sunlit__image_stats local_stats = {0};
    const sunlit__image_stats *stats = NULL;
    if (!ex || !g || !labels.label) {
        status = sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY, "out of memory for detection");
        goto fail;
    }
    ex->width = width;
    ex->height = height;
    ex->params = p;
    ex->nits_per_unit = map->nits_per_unit;

    /* The whole-map figures (image/stats.c): cached by the loader, or one
     * pass over a map whose pixels the caller may have changed. */
    status = sunlit__image_stats_get(map, &local_stats, &stats);
    if (status != SUNLIT_OK) {
        status = sunlit__fail(status, "out of memory for detection");
        goto fail;
    }
    double hemisphere_mean;
    sunlit__segment_means(stats, ex->segment_means, &hemisphere_mean);
    double seed_floor = fmax(p.min_seed_luminance, p.hemisphere_factor * hemisphere_mean);

    /* The map's ceiling (largest channel value of a valid pixel, where a
     * clamp shows first) for the clipping test. */
    double ceiling = stats->ceiling;
    if (stats->valid_pixels == 0) {
        /* Nothing to detect or measure: a report of zeros would pass for a
         * black panorama. */
        status = sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                              "the map (%d x %d) has no valid pixels: every one is NaN, "
                              "infinite or of negative luminance",
                              width, height);
        goto fail;
    }

    int upper = sunlit__upper_rows(height);
    size_t candidate_count = 0, candidate_capacity = 0;
    for (int r = 0; r < upper; ++r) {
        for (int sector = 0; sector < SUNLIT__SECTORS; ++sector) {
            int begin = sunlit__sector_begin(width, sector);
            int end = sunlit__sector_begin(width, sector + 1);
            if (begin == end)
                continue;
            double t1 = p.t1_factor *
                        ex->segment_means[sunlit__segment_of(width, height, r, begin)];
            /* A sector of a row whose brightest pixel fails the test below
             * holds no candidate: skip it whole (nearly all of the map). */
            double top = stats->rows[r].sector_max[sector];
            if (!(top > t1 && top > seed_floor && top > 0.0))
                continue;
            for (int c = begin; c < end; ++c) {
                int64_t index = (int64_t)r * width + c;
                double y = sunlit__valid_luminance(map->rgb + (size_t)index * 3);
                if (!(y > t1 && y > seed_floor && y > 0.0))
                    continue;
                if (candidate_count == candidate_capacity) {
                    candidate_capacity = candidate_capacity ? candidate_capacity * 2 : 256;
                    candidate *grown = realloc(candidates, candidate_capacity * sizeof *grown);
                    if (!grown) {
                        status = sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY,
                                              "out of memory for %zu seed pixels",
                                              candidate_count);
                        goto fail;
                    }
                    candidates = grown;
                }
                candidates[candidate_count].luminance = y;
                candidates[candidate_count].index = index;
                ++candidate_count;
            }
        }
    }
    if (candidate_count > 1)
        qsort(candidates, candidate_count, sizeof *candidates, by_luminance_descending);

    found = calloc((size_t)(p.max_sources > 0 ? p.max_sources : 1), sizeof *found);
    if (!found) {
        status = sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY, "out of memory for sources");
        goto fail;
    }
    int count = 0;
    double radius = p.radius_deg * SUNLIT__DEG;
    for (size_t i = 0; i < candidate_count; ++i) {
        int64_t seed = candidates[i].index;
        if (labels.label[seed])
            continue;
        if (count == p.max_sources)
            break; /* the brighter sources are taken; the rest stay in the residual */
        int seed_row = (int)(seed / width), seed_column = (int)(seed % width);
        double t3 =
            p.t3_factor * ex->segment_means[sunlit__segment_of(width, height, seed_row, seed_column)];
        /* The seed itself always belongs: t3 <= t1 < its luminance. */
        status = grow_region(map, g, &labels, (uint8_t)(count + 1), seed, radius, t3,
                             &found[count].region);
        if (status != SUNLIT_OK)
            goto fail;
        ++count;
    }
    free(candidates);
    candidates = NULL;

    for (int s = 0; s < count; ++s) {
        status = remove_region(map, g, &labels, &found[s].region, p.fill, ceiling,
                               p.clip_tolerance, &found[s].source);
        if (status != SUNLIT_OK)
            goto fail;
        sunlit_source *src = &found[s].source;
        src->illuminance_normal_lx = sunlit__luminance_d(src->irradiance_rgb) * map->nits_per_unit;
        src->illuminance_h_lx *= map->nits_per_unit;
    }

    /* Brightest first. */
    if (count > 1)
        qsort(found, (size_t)count, sizeof *found, ordered_descending);
    /* The sun: the brightest source above the horizon whose colour is
     * plausible daylight. It casts the shadow of the real solar disc,
     * 0.2666 deg in radius (mean solar semi-diameter, Astronomical Almanac),
     * whatever the region the photograph blurred it into. */
    for (int s = 0; s < count; ++s) {
        sunlit_source *src = &found[s].source;
        if (src->elevation_deg > 0.0 && src->colour_plausible) {
            src->is_sun = 1;
            src->disc_radius_deg = SUNLIT__SUN_RADIUS_DEG;
            src->clipped = src->clipped && !carries_clear_sky_sun(map, src);
            break;
        }
    }
    ex->source_count = count;
    size_t slots = count > 0 ? (size_t)count : 1u;
    ex->sources = calloc(slots, sizeof *ex->sources);
    ex->regions = calloc(slots, sizeof *ex->regions);
    if (!ex->sources || !ex->regions) {
        ex->source_count = 0;
        status = sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY, "out of memory for sources");
        goto fail;
    }
    for (int s = 0; s < count; ++s) {
        ex->sources[s] = found[s].source;
        ex->regions[s] = found[s].region;
    }
    free(found);
    free(labels.label);
    free(g);
    sunlit__image_stats_release(&local_stats);
    *out = ex;
    return SUNLIT_OK;

fail:
    if (found) {
        for (int s = 0; s < (p.max_sources > 0 ? p.max_sources : 1); ++s) {
            free(found[s].region.pixels);
            free(found[s].region.fill);
        }
        free(found);
    }
    free(candidates);
    free(labels.label);
    free(g);
    sunlit__image_stats_release(&local_stats);
    sunlit_extraction_destroy(ex);
    return status;
}

/* ---- accessors ----------------------------------------------------------- */

int sunlit_extraction_source_count(const sunlit_extraction *extraction)
{
    return extraction ? extraction->source_count : 0;
}

sunlit_status sunlit_extraction_source(const sunlit_extraction *extraction, int index,
                                       sunlit_source *out)
{
    if (!extraction)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_extraction_source: NULL extraction");
    sunlit_status status = SUNLIT__STRUCT_CHECK(sunlit_source, out, "sunlit_extraction_source");
    if (status != SUNLIT_OK)
        return status;
    if (index < 0 || index >= extraction->source_count)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "source index %d out of range [0, %d)", index,
                            extraction->source_count);
    return SUNLIT__STRUCT_OUT(sunlit_source, out, &extraction->sources[index],
                              "sunlit_extraction_source");
}

static sunlit_status check_same_map(const sunlit_extraction *extraction,
                                    const sunlit_image *map, const char *function)
{
    if (!extraction || !map)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: NULL argument", function);
    if (map->width != extraction->width || map->height != extraction->height)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: the map (%d x %d) is not the one detected (%d x %d)", function,
                            map->width, map->height, extraction->width, extraction->height);
    return SUNLIT_OK;
}

sunlit_status sunlit_extraction_apply(const sunlit_extraction *extraction, sunlit_image *map)
{
    sunlit_status status = check_same_map(extraction, map, "sunlit_extraction_apply");
    if (status != SUNLIT_OK)
        return status;
    for (int s = 0; s < extraction->source_count; ++s) {
        const sunlit__region *region = &extraction->regions[s];
        for (int64_t i = 0; i < region->count; ++i)
            memcpy(map->rgb + (size_t)region->pixels[i] * 3, region->fill + i * 3,
                   3 * sizeof(float));
    }
    sunlit__image_stats_invalidate(map);
    return SUNLIT_OK;
}

sunlit_status sunlit_extraction_residual(const sunlit_extraction *extraction,
                                         const sunlit_image *map, sunlit_image **out)
{
    sunlit_status status = check_same_map(extraction, map, "sunlit_extraction_residual");
    if (status != SUNLIT_OK)
        return status;
    if (!out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_extraction_residual: out is NULL");
    sunlit_image *residual = NULL;
    status = sunlit_image_clone(map, &residual);
    if (status != SUNLIT_OK)
        return status;
    sunlit_extraction_apply(extraction, residual);
    *out = residual;
    return SUNLIT_OK;
}

sunlit_status sunlit_extraction_region(const sunlit_extraction *extraction, int index,
                                       int64_t *indices, int64_t capacity, int64_t *count)
{
    if (!extraction || !count)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_extraction_region: NULL argument");
    if (index < 0 || index >= extraction->source_count)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "source index %d out of range [0, %d)", index,
                            extraction->source_count);
    const sunlit__region *region = &extraction->regions[index];
    if (!indices) {
        *count = region->count;
        return SUNLIT_OK;
    }
    if (capacity < 0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "capacity %lld is negative",
                            (long long)capacity);
    int64_t n = region->count < capacity ? region->count : capacity;
    memcpy(indices, region->pixels, (size_t)n * sizeof *indices);
    *count = n;
    return SUNLIT_OK;
}

sunlit_status sunlit_extraction_segment_means(const sunlit_extraction *extraction,
                                              double means[16])
{
    if (!extraction || !means)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_extraction_segment_means: NULL argument");
    memcpy(means, extraction->segment_means, sizeof extraction->segment_means);
    return SUNLIT_OK;
}

void sunlit_source_init(sunlit_source *value)
{
    if (!value)
        return;
    memset(value, 0, sizeof *value);
    value->size = sizeof *value;
}
