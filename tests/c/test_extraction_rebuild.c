/*
 * test_extraction_rebuild.c — sunlit_extraction_create rebuilds, from what
 * a detection saved (its sources and each source's region), an extraction
 * equal to the detection's: the residual bit for bit, the sources field
 * for field, the regions, the segment means, the analysis, and an
 * environment whose lights, lookups, densities and samples are the same.
 * On Blender's bundled panoramas and on synthetic maps (two suns, a
 * clipped sun, a sun across the seam u = 0/1, a sun at the zenith, a sun
 * with ringing around it, a sky with no source), with the regions as read
 * and sorted (as a farm saves them). Then hostile inputs: each refused with
 * SUNLIT_ERROR_INVALID_ARGUMENT, a message naming the problem, and the
 * out-pointer left NULL.
 */
#include "check.h"
#include "synthetic.h"
#include "test_random.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* What a detection saves: its sources and regions, one after another. */
typedef struct saved {
    int count;
    sunlit_source *sources;
    int64_t *sizes;
    int64_t *pixels;
    int64_t pixel_count;
} saved;

static int by_index(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* The extraction's sources and regions; with `sorted`, each region's
 * indices in ascending order. */
static saved save(const sunlit_extraction *ex, int sorted)
{
    saved s = {0};
    s.count = sunlit_extraction_source_count(ex);
    size_t slots = s.count > 0 ? (size_t)s.count : 1u;
    s.sources = calloc(slots, sizeof *s.sources);
    s.sizes = calloc(slots, sizeof *s.sizes);
    for (int i = 0; i < s.count; ++i) {
        sunlit_source_init(&s.sources[i]);
        CHECK_OK(sunlit_extraction_source(ex, i, &s.sources[i]));
        CHECK_OK(sunlit_extraction_region(ex, i, NULL, 0, &s.sizes[i]));
        s.pixel_count += s.sizes[i];
    }
    s.pixels = calloc(s.pixel_count > 0 ? (size_t)s.pixel_count : 1u, sizeof *s.pixels);
    int64_t offset = 0;
    for (int i = 0; i < s.count; ++i) {
        int64_t written = 0;
        CHECK_OK(sunlit_extraction_region(ex, i, s.pixels + offset, s.sizes[i], &written));
        CHECK(written == s.sizes[i]);
        if (sorted)
            qsort(s.pixels + offset, (size_t)s.sizes[i], sizeof *s.pixels, by_index);
        offset += s.sizes[i];
    }
    return s;
}

static saved copy_saved(const saved *s)
{
    saved c = *s;
    size_t slots = s->count > 0 ? (size_t)s->count : 1u;
    c.sources = malloc(slots * sizeof *c.sources);
    c.sizes = malloc(slots * sizeof *c.sizes);
    c.pixels = malloc((s->pixel_count > 0 ? (size_t)s->pixel_count : 1u) * sizeof *c.pixels);
    memcpy(c.sources, s->sources, slots * sizeof *c.sources);
    memcpy(c.sizes, s->sizes, slots * sizeof *c.sizes);
    memcpy(c.pixels, s->pixels,
           (s->pixel_count > 0 ? (size_t)s->pixel_count : 1u) * sizeof *c.pixels);
    return c;
}

static void free_saved(saved *s)
{
    free(s->sources);
    free(s->sizes);
    free(s->pixels);
}

static sunlit_status rebuild(const sunlit_image *map, const sunlit_detect_params *params,
                             const saved *s, sunlit_extraction **out)
{
    return sunlit_extraction_create(map, params, s->sources, s->count, s->sizes, s->pixels,
                                    s->pixel_count, out);
}

static int same_double(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

static int same_doubles(const double *a, const double *b, int n)
{
    for (int i = 0; i < n; ++i)
        if (!same_double(a[i], b[i]))
            return 0;
    return 1;
}

/* Every field of two sources, doubles bit for bit. */
static int same_source(const sunlit_source *a, const sunlit_source *b)
{
    return same_doubles(a->direction, b->direction, 3) &&
           same_double(a->elevation_deg, b->elevation_deg) &&
           same_double(a->azimuth_deg, b->azimuth_deg) &&
           same_double(a->angular_radius_deg, b->angular_radius_deg) &&
           same_double(a->solid_angle_sr, b->solid_angle_sr) && a->pixels == b->pixels &&
           same_doubles(a->irradiance_rgb, b->irradiance_rgb, 3) &&
           same_double(a->illuminance_normal_lx, b->illuminance_normal_lx) &&
           same_double(a->illuminance_h_lx, b->illuminance_h_lx) &&
           same_double(a->peak_luminance, b->peak_luminance) && a->clipped == b->clipped &&
           same_double(a->disc_radius_deg, b->disc_radius_deg) &&
           same_double(a->region_radius_deg, b->region_radius_deg) && a->is_sun == b->is_sun &&
           a->colour_plausible == b->colour_plausible &&
           same_doubles(a->daylight_rgb, b->daylight_rgb, 3) &&
           same_double(a->colour_duv, b->colour_duv);
}

static int same_light(const sunlit_environment_light *a, const sunlit_environment_light *b)
{
    return same_doubles(a->direction, b->direction, 3) &&
           same_doubles(a->irradiance_rgb, b->irradiance_rgb, 3) &&
           same_double(a->cone_half_angle_deg, b->cone_half_angle_deg) &&
           same_double(a->solid_angle_sr, b->solid_angle_sr) &&
           same_doubles(a->radiance_rgb, b->radiance_rgb, 3) && same_double(a->power, b->power) &&
           a->source_index == b->source_index && a->is_sun == b->is_sun;
}


/* Two environments built from the two extractions (rotated 37 degrees,
 * sources scaled 1.7, strength 0.8): the same info, lights, lookups,
 * densities and samples, bit for bit. */
static void compare_environments(const sunlit_image *map, const sunlit_extraction *a,
                                 const sunlit_extraction *b, const char *what)
{
    sunlit_environment_params p;
    sunlit_environment_params_init(&p);
    sunlit_environment_rotation_z(37.0, p.rotation);
    p.strength = 0.8;
    p.source_scale = 1.7;
    sunlit_environment *ea = NULL, *eb = NULL;
    CHECK_OK(sunlit_environment_create(map, a, &p, &ea));
    CHECK_OK(sunlit_environment_create(map, b, &p, &eb));
    if (!ea || !eb) {
        sunlit_environment_destroy(ea);
        sunlit_environment_destroy(eb);
        return;
    }
    sunlit_environment_info ia, ib;
    sunlit_environment_info_init(&ia);
    sunlit_environment_info_init(&ib);
    CHECK_OK(sunlit_environment_get_info(ea, &ia));
    CHECK_OK(sunlit_environment_get_info(eb, &ib));
    int info_same = ia.light_count == ib.light_count && ia.changed_pixels == ib.changed_pixels &&
                    same_double(ia.map_power, ib.map_power) &&
                    same_double(ia.lights_power, ib.lights_power) &&
                    same_double(ia.camera_map_power, ib.camera_map_power) &&
                    ia.total_bytes == ib.total_bytes;
    if (!info_same)
        fprintf(stderr, "%s: environment info differs (lights %d/%d, changed %lld/%lld)\n", what,
                ia.light_count, ib.light_count, (long long)ia.changed_pixels,
                (long long)ib.changed_pixels);
    CHECK(info_same);
    int lights_same = 1;
    for (int i = 0; i < ia.light_count && i < ib.light_count; ++i) {
        sunlit_environment_light la, lb;
        sunlit_environment_light_init(&la);
        sunlit_environment_light_init(&lb);
        CHECK_OK(sunlit_environment_get_light(ea, i, &la));
        CHECK_OK(sunlit_environment_get_light(eb, i, &lb));
        lights_same &= same_light(&la, &lb);
        /* Lookups along the light itself: the changed pixels are there. */
        double rgb_a[3], rgb_b[3];
        for (int camera = 0; camera <= 1; ++camera) {
            CHECK_OK(sunlit_environment_eval(ea, la.direction, camera, rgb_a));
            CHECK_OK(sunlit_environment_eval(eb, la.direction, camera, rgb_b));
            lights_same &= same_doubles(rgb_a, rgb_b, 3);
        }
    }
    CHECK(lights_same);
    uint64_t state = 0x9e3779b97f4a7c15ull;
    int lookups_same = 1;
    for (int k = 0; k < 2000; ++k) {
        double u1 = test_next_uniform(&state), u2 = test_next_uniform(&state);
        double da[3], db[3], rgb_a[3], rgb_b[3], pdf_a, pdf_b;
        CHECK_OK(sunlit_environment_sample(ea, u1, u2, da, rgb_a, &pdf_a));
        CHECK_OK(sunlit_environment_sample(eb, u1, u2, db, rgb_b, &pdf_b));
        lookups_same &= same_doubles(da, db, 3) && same_doubles(rgb_a, rgb_b, 3) &&
                        same_double(pdf_a, pdf_b);
        double dir[3];
        sunlit_equirect_direction(u1, u2, dir);
        CHECK_OK(sunlit_environment_eval(ea, dir, k & 1, rgb_a));
        CHECK_OK(sunlit_environment_eval(eb, dir, k & 1, rgb_b));
        CHECK_OK(sunlit_environment_pdf(ea, dir, &pdf_a));
        CHECK_OK(sunlit_environment_pdf(eb, dir, &pdf_b));
        lookups_same &= same_doubles(rgb_a, rgb_b, 3) && same_double(pdf_a, pdf_b);
    }
    if (!lookups_same)
        fprintf(stderr, "%s: environment lookups differ\n", what);
    CHECK(lookups_same);
    sunlit_environment_destroy(ea);
    sunlit_environment_destroy(eb);
}

/* The rebuilt extraction equals the detected one in everything a caller
 * can read. */
static void compare_extractions(const sunlit_image *map, const sunlit_extraction *detected,
                                const sunlit_extraction *rebuilt, int sorted, const char *what)
{
    int count = sunlit_extraction_source_count(detected);
    CHECK(sunlit_extraction_source_count(rebuilt) == count);
    if (sunlit_extraction_source_count(rebuilt) != count)
        return;
    int sources_same = 1, regions_same = 1;
    for (int i = 0; i < count; ++i) {
        sunlit_source a, b;
        sunlit_source_init(&a);
        sunlit_source_init(&b);
        CHECK_OK(sunlit_extraction_source(detected, i, &a));
        CHECK_OK(sunlit_extraction_source(rebuilt, i, &b));
        sources_same &= same_source(&a, &b);
        int64_t na = 0, nb = 0;
        CHECK_OK(sunlit_extraction_region(detected, i, NULL, 0, &na));
        CHECK_OK(sunlit_extraction_region(rebuilt, i, NULL, 0, &nb));
        if (na != nb) {
            regions_same = 0;
            continue;
        }
        int64_t *ra = calloc((size_t)na, sizeof *ra), *rb = calloc((size_t)nb, sizeof *rb);
        CHECK_OK(sunlit_extraction_region(detected, i, ra, na, &na));
        CHECK_OK(sunlit_extraction_region(rebuilt, i, rb, nb, &nb));
        if (sorted)
            qsort(ra, (size_t)na, sizeof *ra, by_index);
        regions_same &= memcmp(ra, rb, (size_t)na * sizeof *ra) == 0;
        free(ra);
        free(rb);
    }
    if (!sources_same || !regions_same)
        fprintf(stderr, "%s: sources %s, regions %s\n", what, sources_same ? "same" : "differ",
                regions_same ? "same" : "differ");
    CHECK(sources_same);
    CHECK(regions_same);

    double ma[16], mb[16];
    CHECK_OK(sunlit_extraction_segment_means(detected, ma));
    CHECK_OK(sunlit_extraction_segment_means(rebuilt, mb));
    CHECK(same_doubles(ma, mb, 16));

    sunlit_image *ra = NULL, *rb = NULL;
    CHECK_OK(sunlit_extraction_residual(detected, map, &ra));
    CHECK_OK(sunlit_extraction_residual(rebuilt, map, &rb));
    if (ra && rb) {
        size_t n = (size_t)sunlit_image_width(map) * sunlit_image_height(map) * 3;
        const float *pa = sunlit_image_pixels(ra), *pb = sunlit_image_pixels(rb);
        size_t differing = 0;
        for (size_t k = 0; k < n; ++k)
            differing += memcmp(pa + k, pb + k, sizeof *pa) != 0;
        if (differing)
            fprintf(stderr, "%s: %zu residual channels differ\n", what, differing);
        CHECK(differing == 0);
    }
    sunlit_image_destroy(ra);
    sunlit_image_destroy(rb);

    sunlit_analysis aa, ab;
    sunlit_analysis_init(&aa);
    sunlit_analysis_init(&ab);
    CHECK_OK(sunlit_analyze(map, detected, &aa));
    CHECK_OK(sunlit_analyze(map, rebuilt, &ab));
    CHECK(same_double(aa.sky_illuminance_h, ab.sky_illuminance_h) &&
          same_double(aa.sources_illuminance_h, ab.sources_illuminance_h) &&
          same_double(aa.sun_sky_ratio, ab.sun_sky_ratio) && aa.warnings == ab.warnings &&
          aa.verdict == ab.verdict &&
          same_double(aa.implied_nits_per_unit, ab.implied_nits_per_unit));

    compare_environments(map, detected, rebuilt, what);
}

static double seconds_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Detect on `map`, save, rebuild (regions as read and sorted), compare.
 * Returns the number of sources; *detect_s and *rebuild_s (may be NULL)
 * receive the wall time of each call. */
static int round_trip(const sunlit_image *map, const sunlit_detect_params *params,
                      const char *what, double *detect_s, double *rebuild_s)
{
    double t0 = seconds_now();
    sunlit_extraction *detected = NULL;
    CHECK_OK(sunlit_detect(map, params, &detected));
    double t1 = seconds_now();
    if (!detected)
        return -1;
    int count = sunlit_extraction_source_count(detected);
    for (int sorted = 0; sorted <= 1; ++sorted) {
        saved s = save(detected, sorted);
        sunlit_extraction *rebuilt = NULL;
        double t2 = seconds_now();
        CHECK_OK(rebuild(map, params, &s, &rebuilt));
        double t3 = seconds_now();
        if (rebuilt)
            compare_extractions(map, detected, rebuilt, sorted, what);
        if (sorted && detect_s)
            *detect_s = t1 - t0;
        if (sorted && rebuild_s)
            *rebuild_s = t3 - t2;
        sunlit_extraction_destroy(rebuilt);
        free_saved(&s);
    }
    sunlit_extraction_destroy(detected);
    return count;
}

/* Blender's bundled worlds (blender-data, CC0; lossy DWAB: ringing and
 * negative channels), at full size, both fill modes. */
static void test_bundled_panoramas(void)
{
    const char *dir = "/usr/share/blender/datafiles/studiolights/world";
    const char *names[] = {"forest", "sunrise", "city", "sunset",
                           "courtyard", "interior", "night", "studio"};
    for (size_t i = 0; i < sizeof names / sizeof *names; ++i) {
        char path[256];
        snprintf(path, sizeof path, "%s/%s.exr", dir, names[i]);
        sunlit_image *map = NULL;
        if (sunlit_image_load(path, &map) != SUNLIT_OK) {
            printf("  %s: not installed (%s)\n", names[i], sunlit_last_error());
            continue;
        }
        sunlit_detect_params params;
        sunlit_detect_params_init(&params);
        double detect_s = 0.0, rebuild_s = 0.0;
        int count = round_trip(map, &params, names[i], &detect_s, &rebuild_s);
        params.fill = SUNLIT_FILL_ZERO;
        round_trip(map, &params, names[i], NULL, NULL);
        printf("  %s (%d x %d): %d sources; detect %.2f ms, rebuild %.2f ms\n", names[i],
               sunlit_image_width(map), sunlit_image_height(map), count, 1e3 * detect_s,
               1e3 * rebuild_s);
        sunlit_image_destroy(map);
    }
}

static sunlit_image *sky_with_disc(int width, double elevation, double azimuth,
                                   double radius_deg, double l)
{
    sunlit_image *map = syn_uniform(width, width / 2, 1.0f);
    double dir[3];
    sunlit_elevation_azimuth_to_direction(elevation, azimuth, dir);
    syn_add_disc(map, dir, radius_deg * SYN_DEG, l, 16);
    return map;
}

static void synthetic(sunlit_image *map, int expected_sources, const char *what)
{
    sunlit_detect_params params;
    sunlit_detect_params_init(&params);
    int count = round_trip(map, &params, what, NULL, NULL);
    params.fill = SUNLIT_FILL_ZERO;
    round_trip(map, &params, what, NULL, NULL);
    if (count != expected_sources)
        fprintf(stderr, "%s: %d sources, expected %d\n", what, count, expected_sources);
    CHECK(count == expected_sources);
    printf("  %s: %d sources\n", what, count);
    sunlit_image_destroy(map);
}

static void test_synthetic_maps(void)
{
    /* Two suns far apart. */
    sunlit_image *map = sky_with_disc(512, 30.0, 90.0, 1.0, 1e5);
    double b[3];
    sunlit_elevation_azimuth_to_direction(50.0, 250.0, b);
    syn_add_disc(map, b, 1.0 * SYN_DEG, 3e5, 16);
    synthetic(map, 2, "two suns");

    /* A clipped sun: a plateau at the map's ceiling, ~1000 x its sky. */
    map = syn_uniform(1024, 512, 20.0f);
    float *p = sunlit_image_pixels_mutable(map);
    for (int y = 150; y < 153; ++y)
        for (int x = 600; x < 603; ++x)
            for (int k = 0; k < 3; ++k)
                p[((size_t)y * 1024 + x) * 3 + k] = 32000.0f;
    synthetic(map, 1, "clipped sun");

    /* The seam: azimuth 270 (west, -X) is u = 0 = 1, the region wraps. */
    synthetic(sky_with_disc(1024, 20.0, 270.0, 1.5, 1e5), 1, "sun across the seam");
    /* The zenith: the region covers the pole and whole rows. */
    synthetic(sky_with_disc(1024, 89.6, 10.0, 1.0, 1e5), 1, "sun at the zenith");
    /* The horizon: the region reaches below it. */
    synthetic(sky_with_disc(1024, 0.5, 200.0, 1.0, 1e5), 1, "sun on the horizon");

    /* Ringing: pixels of negative luminance around the sun join its region. */
    map = sky_with_disc(512, 40.0, 120.0, 1.0, 1e5);
    double dir[3];
    sunlit_elevation_azimuth_to_direction(40.0, 120.0, dir);
    double u, v;
    sunlit_equirect_uv(dir, &u, &v);
    int cx = (int)(u * 512), cy = (int)(v * 256);
    p = sunlit_image_pixels_mutable(map);
    for (int k = -4; k <= 4; k += 8)
        for (int c = 0; c < 3; ++c) {
            p[((size_t)cy * 512 + (cx + k)) * 3 + c] = -30.0f;
            p[((size_t)(cy + k) * 512 + cx) * 3 + c] = -30.0f;
        }
    synthetic(map, 1, "sun with ringing");

    /* Nothing to find: zero sources rebuild the empty extraction. */
    synthetic(syn_uniform(64, 32, 2.0f), 0, "uniform sky");
}

/* A hostile variant: refused with SUNLIT_ERROR_INVALID_ARGUMENT, its
 * message holding `words`, the out-pointer left NULL. */
static void refused(const sunlit_image *map, const sunlit_detect_params *params, const saved *s,
                    const char *words, const char *what)
{
    sunlit_extraction *out = NULL;
    sunlit_clear_error();
    sunlit_status status = rebuild(map, params, s, &out);
    int ok = status == SUNLIT_ERROR_INVALID_ARGUMENT && out == NULL &&
             strstr(sunlit_last_error(), words) != NULL;
    if (!ok)
        fprintf(stderr, "%s: %s, out %s, message \"%s\" (expected \"%s\")\n", what,
                sunlit_status_name(status), out ? "set" : "NULL", sunlit_last_error(), words);
    CHECK(ok);
    sunlit_extraction_destroy(out);
}

static void test_hostile_inputs(void)
{
    sunlit_image *map = sky_with_disc(256, 30.0, 90.0, 2.0, 1e5);
    double b[3];
    sunlit_elevation_azimuth_to_direction(50.0, 250.0, b);
    syn_add_disc(map, b, 2.0 * SYN_DEG, 3e5, 16);
    sunlit_extraction *detected = NULL;
    CHECK_OK(sunlit_detect(map, NULL, &detected));
    if (!detected || sunlit_extraction_source_count(detected) != 2) {
        CHECK(!"the hostile tests need a detection of two sources");
        sunlit_extraction_destroy(detected);
        sunlit_image_destroy(map);
        return;
    }
    saved good = save(detected, 1);
    int64_t first_of_second = good.sizes[0];
    int64_t map_pixels = (int64_t)sunlit_image_width(map) * sunlit_image_height(map);
    sunlit_extraction *out = NULL;
    CHECK_OK(rebuild(map, NULL, &good, &out));
    CHECK(out != NULL);
    sunlit_extraction_destroy(out);

    saved s = copy_saved(&good);
    s.pixels[3] = map_pixels;
    refused(map, NULL, &s, "outside the map", "index one past the map");
    s.pixels[3] = -1;
    refused(map, NULL, &s, "outside the map", "negative index");
    free_saved(&s);

    s = copy_saved(&good);
    s.pixels[1] = s.pixels[0];
    refused(map, NULL, &s, "twice", "duplicate index within a region");
    free_saved(&s);
    s = copy_saved(&good);
    s.pixels[first_of_second] = s.pixels[0];
    refused(map, NULL, &s, "again in a later one", "duplicate index across regions");
    free_saved(&s);

    /* Zero sources with pixels left over; a region of no pixel; counts
     * outside their range. */
    s = copy_saved(&good);
    s.count = 0;
    refused(map, NULL, &s, "add up to 0", "zero sources, pixels given");
    s.count = 2;
    s.sizes[1] = 0;
    refused(map, NULL, &s, "at least its seed", "a region of zero pixels");
    s.count = -1;
    refused(map, NULL, &s, "source_count -1", "a negative source count");
    s.count = 17;
    refused(map, NULL, &s, "source_count 17", "more sources than max_sources");
    free_saved(&s);
    s = copy_saved(&good);
    s.count = 0;
    s.pixel_count = 0;
    CHECK_OK(rebuild(map, NULL, &s, &out));
    CHECK(out != NULL && sunlit_extraction_source_count(out) == 0);
    if (out) {
        sunlit_image *residual = NULL;
        CHECK_OK(sunlit_extraction_residual(out, map, &residual));
        CHECK(residual && memcmp(sunlit_image_pixels(residual), sunlit_image_pixels(map),
                                 (size_t)map_pixels * 3 * sizeof(float)) == 0);
        sunlit_image_destroy(residual);
    }
    sunlit_extraction_destroy(out);
    out = NULL;
    free_saved(&s);

    /* NaN and infinite fields. */
    struct {
        size_t offset;
        double value;
        const char *words;
    } fields[] = {
        {offsetof(sunlit_source, direction) + sizeof(double), NAN, "direction[1] is nan"},
        {offsetof(sunlit_source, irradiance_rgb), NAN, "irradiance_rgb[0] is nan"},
        {offsetof(sunlit_source, colour_duv), NAN, "colour_duv is nan"},
        {offsetof(sunlit_source, illuminance_h_lx), NAN, "illuminance_h_lx is nan"},
        {offsetof(sunlit_source, peak_luminance), INFINITY, "peak_luminance is inf"},
        {offsetof(sunlit_source, elevation_deg), -INFINITY, "elevation_deg is -inf"},
    };
    for (size_t f = 0; f < sizeof fields / sizeof *fields; ++f) {
        s = copy_saved(&good);
        memcpy((char *)&s.sources[1] + fields[f].offset, &fields[f].value, sizeof(double));
        refused(map, NULL, &s, fields[f].words, fields[f].words);
        free_saved(&s);
    }

    /* Counts that disagree. */
    s = copy_saved(&good);
    s.sources[0].pixels += 1;
    refused(map, NULL, &s, "has pixels", "source pixels != region size");
    free_saved(&s);
    s = copy_saved(&good);
    s.pixel_count -= 1;
    refused(map, NULL, &s, "pixel_count", "pixel_count short of the sizes");
    free_saved(&s);
    s = copy_saved(&good);
    s.sizes[0] -= 1;
    s.sizes[1] += 1;
    refused(map, NULL, &s, "has pixels", "a pixel moved from one region to the next");
    free_saved(&s);

    /* Sources that no detection gives, or of another map. */
    s = copy_saved(&good);
    s.sources[0].direction[0] *= 1.01;
    refused(map, NULL, &s, "unit length", "a direction not of unit length");
    free_saved(&s);
    s = copy_saved(&good);
    s.sources[1].is_sun = 1;
    s.sources[0].is_sun = 1;
    refused(map, NULL, &s, "earlier one", "two suns");
    free_saved(&s);
    s = copy_saved(&good);
    s.sources[0].clipped = 2;
    refused(map, NULL, &s, "clipped is 2", "a flag of 2");
    free_saved(&s);
    s = copy_saved(&good);
    sunlit_source swap = s.sources[0];
    s.sources[0] = s.sources[1];
    s.sources[1] = swap;
    int64_t swapped_sizes[2] = {s.sizes[1], s.sizes[0]};
    int64_t *swapped = malloc((size_t)s.pixel_count * sizeof *swapped);
    memcpy(swapped, good.pixels + good.sizes[0], (size_t)good.sizes[1] * sizeof *swapped);
    memcpy(swapped + good.sizes[1], good.pixels, (size_t)good.sizes[0] * sizeof *swapped);
    memcpy(s.sizes, swapped_sizes, sizeof swapped_sizes);
    memcpy(s.pixels, swapped, (size_t)s.pixel_count * sizeof *swapped);
    free(swapped);
    refused(map, NULL, &s, "brightest first", "sources out of order");
    free_saved(&s);
    s = copy_saved(&good);
    s.sources[1].size = 0;
    refused(map, NULL, &s, "element 1", "an element never initialised");
    free_saved(&s);

    /* The map changed: another scale, another size. */
    sunlit_image *other = NULL;
    CHECK_OK(sunlit_image_clone(map, &other));
    CHECK_OK(sunlit_image_set_nits_per_unit(other, 1000.0));
    refused(other, NULL, &good, "not the one detected", "the map at another scale");
    sunlit_image_destroy(other);
    other = syn_uniform(512, 256, 1.0f);
    refused(other, NULL, &good, "cover", "a map of another size");
    sunlit_image_destroy(other);
    other = syn_uniform(2, 1, 1.0f);
    refused(other, NULL, &good, "at least 4 x 2", "a map too small to detect");
    sunlit_image_destroy(other);
    other = syn_uniform(256, 128, NAN);
    s = copy_saved(&good);
    s.count = 0;
    s.pixel_count = 0;
    refused(other, NULL, &s, "no valid pixels", "a map with no valid pixel");
    free_saved(&s);
    sunlit_image_destroy(other);

    /* Parameters and NULLs. */
    sunlit_detect_params params;
    sunlit_detect_params_init(&params);
    params.fill = (sunlit_fill_mode)7;
    refused(map, &params, &good, "fill mode 7", "an unknown fill mode");
    sunlit_detect_params_init(&params);
    params.max_sources = 1;
    refused(map, &params, &good, "max_sources", "more sources than these params allow");
    s = copy_saved(&good);
    sunlit_source *keep = s.sources;
    s.sources = NULL;
    refused(map, NULL, &s, "sources is NULL", "NULL sources");
    s.sources = keep;
    int64_t *keep_pixels = s.pixels;
    s.pixels = NULL;
    refused(map, NULL, &s, "region_pixels is NULL", "NULL pixels");
    s.pixels = keep_pixels;
    free_saved(&s);
    CHECK_STATUS(sunlit_extraction_create(NULL, NULL, good.sources, good.count, good.sizes,
                                          good.pixels, good.pixel_count, &out),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(out == NULL);
    CHECK_STATUS(sunlit_extraction_create(map, NULL, good.sources, good.count, good.sizes,
                                          good.pixels, good.pixel_count, NULL),
                 SUNLIT_ERROR_INVALID_ARGUMENT);

    free_saved(&good);
    sunlit_extraction_destroy(detected);
    sunlit_image_destroy(map);
}

int main(void)
{
    test_bundled_panoramas();
    test_synthetic_maps();
    test_hostile_inputs();
    return check_report("test_extraction_rebuild");
}
