/*
 * rebuild.c — an extraction rebuilt from what a detection saved (the map,
 * the detection's parameters, the sources and each source's region), so
 * that a render farm detects once per job and every task rebuilds the same
 * residual and lights (docs/farm.md).
 *
 * The residual is not saved but made again: fill.c decides each region
 * pixel's fill from the map and the set of every region's pixels, exactly
 * as detection does once its regions are grown, so the same map and the
 * same regions give the same fills bit for bit, whatever the order of the
 * pixels or of the regions. The sources are the caller's, checked for what
 * a detection can produce (sunlit.h lists the checks).
 */
#include "detect.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const FN = "sunlit_extraction_create";

/* The double fields of a source that are never NaN, and never infinite
 * unless noted (the illuminances are map units times the map's
 * nits_per_unit, which may overflow for an absurd scale). */
typedef struct double_field {
    const char *name;
    size_t offset;
    int count;
    int may_overflow;
} double_field;

#define SOURCE_FIELD(name, count, may_overflow) \
    {#name, offsetof(sunlit_source, name), (count), (may_overflow)}

static const double_field source_fields[] = {
    SOURCE_FIELD(direction, 3, 0),
    SOURCE_FIELD(elevation_deg, 1, 0),
    SOURCE_FIELD(azimuth_deg, 1, 0),
    SOURCE_FIELD(angular_radius_deg, 1, 0),
    SOURCE_FIELD(solid_angle_sr, 1, 0),
    SOURCE_FIELD(irradiance_rgb, 3, 0),
    SOURCE_FIELD(illuminance_normal_lx, 1, 1),
    SOURCE_FIELD(illuminance_h_lx, 1, 1),
    SOURCE_FIELD(peak_luminance, 1, 0),
    SOURCE_FIELD(disc_radius_deg, 1, 0),
    SOURCE_FIELD(region_radius_deg, 1, 0),
    SOURCE_FIELD(daylight_rgb, 3, 0),
    SOURCE_FIELD(colour_duv, 1, 0),
};

/* a and b equal, or within `relative` of each other (infinities must
 * match exactly). */
static int close_enough(double a, double b, double relative)
{
    if (a == b)
        return 1;
    return isfinite(a) && isfinite(b) && fabs(a - b) <= relative * fmax(fabs(a), fabs(b));
}

/* The checks of one source that need no map (sunlit.h). */
static sunlit_status check_source(const sunlit_source *s, int i, int64_t region_size)
{
    for (size_t f = 0; f < sizeof source_fields / sizeof *source_fields; ++f) {
        const double_field *field = &source_fields[f];
        const double *values = (const double *)((const char *)s + field->offset);
        for (int k = 0; k < field->count; ++k) {
            double v = values[k];
            if (isnan(v) || (isinf(v) && !field->may_overflow)) {
                char element[16] = "";
                if (field->count > 1)
                    snprintf(element, sizeof element, "[%d]", k);
                return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                    "%s: source %d: %s%s is %g, expected a finite number", FN,
                                    i, field->name, element, v);
            }
        }
    }
    if (s->pixels != region_size)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: source %d has pixels %lld but its region %lld indices", FN, i,
                            (long long)s->pixels, (long long)region_size);
    const double *d = s->direction;
    double length2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (!(fabs(length2 - 1.0) <= 1e-9))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: source %d: direction (%g, %g, %g) is not of unit length", FN,
                            i, d[0], d[1], d[2]);
    if (!(s->elevation_deg >= -90.0 && s->elevation_deg <= 90.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: source %d: elevation_deg %g is outside [-90, 90]", FN, i,
                            s->elevation_deg);
    if (!(s->azimuth_deg >= 0.0 && s->azimuth_deg < 360.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: source %d: azimuth_deg %g is outside [0, 360)", FN, i,
                            s->azimuth_deg);
    const struct {
        const char *name;
        double value;
    } radii[] = {{"angular_radius_deg", s->angular_radius_deg},
                 {"disc_radius_deg", s->disc_radius_deg},
                 {"region_radius_deg", s->region_radius_deg}};
    for (size_t r = 0; r < sizeof radii / sizeof *radii; ++r)
        if (!(radii[r].value >= 0.0 && radii[r].value <= 180.0))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: source %d: %s %g is outside [0, 180]", FN, i,
                                radii[r].name, radii[r].value);
    const struct {
        const char *name;
        int value;
    } flags[] = {{"clipped", s->clipped},
                 {"is_sun", s->is_sun},
                 {"colour_plausible", s->colour_plausible}};
    for (size_t f = 0; f < sizeof flags / sizeof *flags; ++f)
        if (flags[f].value != 0 && flags[f].value != 1)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: source %d: %s is %d, expected 0 or 1", FN, i, flags[f].name,
                                flags[f].value);
    if (isinf(s->illuminance_h_lx) && !isinf(s->illuminance_normal_lx))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: source %d: illuminance_h_lx is infinite but "
                            "illuminance_normal_lx %g is not",
                            FN, i, s->illuminance_normal_lx);
    return SUNLIT_OK;
}

/* The checks against the map: the illuminance at the map's scale, the
 * solid angle of the region. */
static sunlit_status check_source_on_map(const sunlit_image *map, const sunlit_source *s, int i,
                                         const int64_t *pixels, int64_t count)
{
    double expected = sunlit__luminance_d(s->irradiance_rgb) * map->nits_per_unit;
    if (!close_enough(s->illuminance_normal_lx, expected, 1e-12))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: source %d: illuminance_normal_lx %.17g is not the luminance of "
                            "its irradiance_rgb at the map's %g nits per unit (%.17g): the map "
                            "or its scale is not the one detected",
                            FN, i, s->illuminance_normal_lx, map->nits_per_unit, expected);
    double solid_angle = 0.0;
    for (int64_t k = 0; k < count; ++k)
        solid_angle += sunlit_equirect_pixel_solid_angle(map->width, map->height,
                                                         (int)(pixels[k] / map->width));
    if (!close_enough(s->solid_angle_sr, solid_angle, 1e-9))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: source %d: solid_angle_sr %.17g, but its region's %lld pixels "
                            "cover %.17g sr",
                            FN, i, s->solid_angle_sr, (long long)count, solid_angle);
    return SUNLIT_OK;
}

/* Every index inside the map and none twice: labels (one byte per pixel of
 * the rows [0, labels->rows), allocated here) get source i + 1 at each
 * pixel of region i. */
static sunlit_status label_regions(const sunlit_image *map, int source_count,
                                   const int64_t *region_sizes, const int64_t *region_pixels,
                                   sunlit__label_map *labels)
{
    int64_t pixel_total = (int64_t)map->width * map->height, offset = 0, last_row = -1;
    for (int i = 0; i < source_count; ++i)
        for (int64_t k = 0; k < region_sizes[i]; ++k, ++offset) {
            int64_t index = region_pixels[offset];
            if (index < 0 || index >= pixel_total)
                return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                    "%s: region %d, pixel %lld: index %lld is outside the map "
                                    "(%d x %d: [0, %lld))",
                                    FN, i, (long long)k, (long long)index, map->width,
                                    map->height, (long long)pixel_total);
            if (index / map->width > last_row)
                last_row = index / map->width;
        }
    labels->width = map->width;
    labels->rows = (int)(last_row + 1);
    labels->label = NULL;
    if (labels->rows == 0)
        return SUNLIT_OK;
    labels->label = sunlit__calloc_array((size_t)labels->rows * (size_t)map->width, 1,
                                         "region labels");
    if (!labels->label)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    offset = 0;
    for (int i = 0; i < source_count; ++i)
        for (int64_t k = 0; k < region_sizes[i]; ++k, ++offset) {
            int64_t index = region_pixels[offset];
            uint8_t *label = &labels->label[index];
            if (*label) {
                int row = (int)(index / map->width), column = (int)(index % map->width);
                return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                    "%s: pixel %lld (row %d, column %d) is in region %d %s; "
                                    "regions hold each pixel once",
                                    FN, (long long)index, row, column, *label - 1,
                                    *label - 1 == i ? "twice" : "and again in a later one");
            }
            *label = (uint8_t)(i + 1);
        }
    return SUNLIT_OK;
}

static sunlit_status check_arguments(const sunlit_image *map, const sunlit_detect_params *p,
                                     const sunlit_source *sources, int source_count,
                                     const int64_t *region_sizes, const int64_t *region_pixels,
                                     int64_t pixel_count, sunlit_extraction **out)
{
    if (!map || !out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", FN,
                            !map ? "map" : "out");
    if (map->width < 4 || map->height < 2)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: a map of %d x %d pixels cannot have been detected: detection "
                            "needs at least 4 x 2 (width x height)",
                            FN, map->width, map->height);
    if (source_count < 0 || source_count > p->max_sources)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: source_count %d is outside [0, %d] (max_sources of the "
                            "detection's parameters)",
                            FN, source_count, p->max_sources);
    if (source_count > 0 && (!sources || !region_sizes))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %d sources but %s is NULL", FN,
                            source_count, !sources ? "sources" : "region_sizes");
    if (pixel_count < 0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: pixel_count %lld is negative",
                            FN, (long long)pixel_count);
    if (pixel_count > 0 && !region_pixels)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: pixel_count %lld but region_pixels is NULL", FN,
                            (long long)pixel_count);
    /* The sizes add up to pixel_count before any index is read, so no
     * read goes past the caller's array. */
    int64_t total = 0, pixel_total = (int64_t)map->width * map->height;
    for (int i = 0; i < source_count; ++i) {
        if (region_sizes[i] < 1)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: region %d has %lld pixels; a region holds at least its "
                                "seed",
                                FN, i, (long long)region_sizes[i]);
        if (region_sizes[i] > pixel_total - total)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: the regions up to %d hold more pixels than the map's %lld",
                                FN, i, (long long)pixel_total);
        total += region_sizes[i];
    }
    if (total != pixel_count)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: the %d region sizes add up to %lld, pixel_count is %lld", FN,
                            source_count, (long long)total, (long long)pixel_count);
    return SUNLIT_OK;
}

sunlit_status sunlit_extraction_create(const sunlit_image *map, const sunlit_detect_params *params,
                                       const sunlit_source *sources, int source_count,
                                       const int64_t *region_sizes, const int64_t *region_pixels,
                                       int64_t pixel_count, sunlit_extraction **out)
{
    sunlit_detect_params p;
    sunlit_detect_params_init(&p);
    sunlit_status status = SUNLIT_OK;
    if (params)
        status = SUNLIT__STRUCT_IN(sunlit_detect_params, &p, params, FN);
    if (status == SUNLIT_OK)
        status = sunlit_detect_params_validate(&p);
    if (status == SUNLIT_OK)
        status = check_arguments(map, &p, sources, source_count, region_sizes, region_pixels,
                                 pixel_count, out);
    if (status != SUNLIT_OK)
        return status;

    size_t slots = source_count > 0 ? (size_t)source_count : 1u;
    sunlit_extraction *ex = calloc(1, sizeof *ex);
    sunlit_source *given = sunlit__calloc_array(slots, sizeof *given, "sources");
    sunlit__label_map labels = {NULL, map->width, 0};
    sunlit__image_stats local_stats = {0};
    const sunlit__image_stats *stats = NULL;
    if (ex) {
        ex->sources = sunlit__calloc_array(slots, sizeof *ex->sources, "sources");
        ex->regions = sunlit__calloc_array(slots, sizeof *ex->regions, "regions");
    }
    if (!ex || !given || !ex->sources || !ex->regions) {
        status = sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY, "%s: out of memory for %d sources",
                              FN, source_count);
        goto done;
    }
    /* Regions are freed with the extraction from here on. */
    ex->source_count = source_count;
    ex->width = map->width;
    ex->height = map->height;
    ex->params = p;
    ex->nits_per_unit = map->nits_per_unit;

    for (int i = 0; i < source_count; ++i)
        sunlit_source_init(&given[i]);
    status = SUNLIT__STRUCT_IN_ARRAY(sunlit_source, given, source_count, sources, FN);
    if (status == SUNLIT_OK)
        status = label_regions(map, source_count, region_sizes, region_pixels, &labels);
    int64_t offset = 0;
    int suns = 0;
    for (int i = 0; i < source_count && status == SUNLIT_OK; ++i) {
        status = check_source(&given[i], i, region_sizes[i]);
        if (status == SUNLIT_OK)
            status = check_source_on_map(map, &given[i], i, region_pixels + offset,
                                         region_sizes[i]);
        if (status == SUNLIT_OK && given[i].is_sun && ++suns > 1)
            status = sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                  "%s: source %d is the sun, and so is an earlier one", FN, i);
        if (status == SUNLIT_OK && i > 0 &&
            given[i].illuminance_normal_lx > given[i - 1].illuminance_normal_lx)
            status = sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                  "%s: source %d (%g lx) is brighter than source %d (%g lx): "
                                  "sources come brightest first",
                                  FN, i, given[i].illuminance_normal_lx, i - 1,
                                  given[i - 1].illuminance_normal_lx);
        offset += region_sizes[i];
    }
    if (status == SUNLIT_OK) {
        /* The map's statistics, as detection reads them: the segment means
         * and whether the map has a valid pixel at all. */
        status = sunlit__image_stats_get(map, &local_stats, &stats);
        if (status != SUNLIT_OK)
            status = sunlit__fail(status, "%s: out of memory for the map's statistics", FN);
    }
    if (status == SUNLIT_OK && stats->valid_pixels == 0)
        status = sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                              "%s: the map (%d x %d) has no valid pixels (every one is NaN, "
                              "infinite or of negative luminance): it cannot have been detected",
                              FN, map->width, map->height);
    if (status != SUNLIT_OK)
        goto done;
    double hemisphere_mean;
    sunlit__segment_means(stats, ex->segment_means, &hemisphere_mean);

    offset = 0;
    for (int i = 0; i < source_count; ++i) {
        sunlit__region *region = &ex->regions[i];
        int64_t count = region_sizes[i];
        region->pixels = sunlit__alloc_array((size_t)count, sizeof *region->pixels,
                                             "region pixels");
        if (!region->pixels) {
            status = SUNLIT_ERROR_OUT_OF_MEMORY;
            goto done;
        }
        memcpy(region->pixels, region_pixels + offset, (size_t)count * sizeof *region->pixels);
        region->count = region->capacity = count;
        offset += count;
        double surround_sum;
        status = sunlit__region_fill(map, &labels, region, p.fill, &surround_sum);
        if (status != SUNLIT_OK)
            goto done;
        ex->sources[i] = given[i];
    }

done:
    free(given);
    free(labels.label);
    sunlit__image_stats_release(&local_stats);
    if (status != SUNLIT_OK) {
        sunlit_extraction_destroy(ex);
        return status;
    }
    *out = ex;
    return SUNLIT_OK;
}
