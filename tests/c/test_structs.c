/*
 * test_structs.c — the binary-compatibility rule of the public structs
 * (sunlit.h, docs/api.md): every params and result struct starts with a
 * size field that its _init sets and every entry point checks.
 *
 * For each struct, through a real entry point:
 *   - a caller passing the struct's minimum size (an older, shorter caller;
 *     in 0.2 the minimum is the whole struct) is served;
 *   - a size of 0, of garbage, one byte short of the minimum, or larger
 *     than the library's (a newer header) is refused with
 *     SUNLIT_ERROR_INVALID_ARGUMENT and a message naming the struct, and an
 *     output struct is left untouched;
 * arrays of result structs take their stride from the first element and
 * refuse an element of another size; the exported layout table agrees with
 * the compiler's offsetof and sizeof.
 */
#include "check.h"
#include "synthetic.h"
#include "sunlit.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* ---- a context the entry points run on ---------------------------------- */

static sunlit_image *sky_map;       /* a rendered CIE clear sky with its sun */
static sunlit_extraction *sky_ex;   /* its detection */
static sunlit_datetime when;        /* the instant the sky was rendered for */
static sunlit_solar_params where;   /* and the place */
static double sun_dir[3];           /* the detected sun, image frame */

static int setup(void)
{
    sunlit_solar_params_init(&where);
    where.latitude_deg = 48.85;
    where.longitude_deg = 2.35;
    sunlit_datetime_init(&when);
    when.year = 2024;
    when.month = 6;
    when.day = 21;
    when.hour = 14;
    when.utc_offset_hours = 2.0;
    sunlit_sun_position sun;
    sunlit_sun_position_init(&sun);
    CHECK_OK(sunlit_sun_position_compute(&where, &when, &sun));
    sunlit_sky_render_params p;
    sunlit_sky_render_params_init(&p);
    p.width = 256;
    p.supersampling = 1;
    p.sun_elevation_deg = sun.elevation_deg;
    p.sun_azimuth_deg = sun.azimuth_deg;
    p.day_of_year = 173;
    CHECK_OK(sunlit_sky_render(&p, &sky_map, NULL, NULL));
    if (!sky_map)
        return 0;
    CHECK_OK(sunlit_detect(sky_map, NULL, &sky_ex));
    if (!sky_ex || sunlit_extraction_source_count(sky_ex) < 1)
        return 0;
    sunlit_source s;
    sunlit_source_init(&s);
    CHECK_OK(sunlit_extraction_source(sky_ex, 0, &s));
    memcpy(sun_dir, s.direction, sizeof sun_dir);
    return 1;
}

/* ---- one wrapper per struct: the entry point with the struct under test -- */

typedef void (*init_fn)(void *);
typedef sunlit_status (*call_fn)(void *);

static void init_detect_params(void *s) { sunlit_detect_params_init(s); }
static sunlit_status call_detect_params(void *s)
{
    sunlit_extraction *ex = NULL;
    sunlit_status status = sunlit_detect(sky_map, s, &ex);
    sunlit_extraction_destroy(ex);
    return status;
}

static void init_sky_render_params(void *s)
{
    sunlit_sky_render_params_init(s);
    ((sunlit_sky_render_params *)s)->width = 16;
    ((sunlit_sky_render_params *)s)->supersampling = 1;
}
static sunlit_status call_sky_render_params(void *s)
{
    sunlit_image *image = NULL;
    sunlit_status status = sunlit_sky_render(s, &image, NULL, NULL);
    sunlit_image_destroy(image);
    return status;
}

static void init_sky_render_info(void *s) { sunlit_sky_render_info_init(s); }
static sunlit_status call_sky_render_info(void *s)
{
    sunlit_sky_render_params p;
    init_sky_render_params(&p);
    sunlit_image *image = NULL;
    sunlit_status status = sunlit_sky_render(&p, &image, s, NULL);
    sunlit_image_destroy(image);
    return status;
}

static void init_brdf_model_params(void *s) { sunlit_brdf_model_params_init(s); }
static sunlit_status call_brdf_model_params(void *s)
{
    const double wi[3] = {0.0, 0.0, 1.0}, wo[3] = {0.6, 0.0, 0.8};
    double rgb[3];
    return sunlit_brdf_model_evaluate(s, wi, wo, rgb);
}

static void init_solar_params(void *s) { sunlit_solar_params_init(s); }
static sunlit_status call_solar_params(void *s)
{
    sunlit_sun_position pos;
    sunlit_sun_position_init(&pos);
    return sunlit_sun_position_compute(s, &when, &pos);
}

static void init_datetime(void *s) { sunlit_datetime_init(s); }
static sunlit_status call_datetime_in(void *s)
{
    double jd;
    return sunlit_datetime_to_julian_day(s, &jd);
}
static sunlit_status call_datetime_out(void *s)
{
    return sunlit_datetime_parse("2003-10-17T12:30:30-07:00", s);
}

static void init_sun_position(void *s) { sunlit_sun_position_init(s); }
static sunlit_status call_sun_position(void *s)
{
    return sunlit_sun_position_compute(&where, &when, s);
}

static void init_sun_day(void *s) { sunlit_sun_day_init(s); }
static sunlit_status call_sun_day(void *s) { return sunlit_sun_day_compute(&where, &when, s); }

static void init_location(void *s) { sunlit_location_init(s); }
static sunlit_status call_location(void *s) { return sunlit_location_get(0, s); }

static void init_time_zone_offset(void *s) { sunlit_time_zone_offset_init(s); }
static sunlit_status call_time_zone_offset(void *s)
{
    return sunlit_time_zone_offset_at("Europe/Berlin", 1.7e9, s);
}

static void init_source(void *s) { sunlit_source_init(s); }
static sunlit_status call_source(void *s) { return sunlit_extraction_source(sky_ex, 0, s); }

static void init_analysis(void *s) { sunlit_analysis_init(s); }
static sunlit_status call_analysis(void *s) { return sunlit_analyze(sky_map, sky_ex, s); }

static void init_daylight(void *s) { sunlit_daylight_init(s); }
static sunlit_status call_daylight(void *s)
{
    return sunlit_daylight_compute(30.0, 0, SUNLIT_SKY_CLEAR, s);
}

static void init_image_file_info(void *s) { sunlit_image_file_info_init(s); }
static sunlit_status call_image_file_info(void *s) { return sunlit_image_get_file_info(sky_map, s); }

static void init_compensation_params(void *s) { sunlit_compensation_params_init(s); }
static sunlit_status call_compensation_params(void *s)
{
    sunlit_compensation c;
    sunlit_compensation_init(&c);
    return sunlit_correct_compensate(sky_map, sky_ex, s, &c);
}

static void init_compensation(void *s) { sunlit_compensation_init(s); }
static sunlit_status call_compensation(void *s)
{
    return sunlit_correct_compensate(sky_map, sky_ex, NULL, s);
}

static void init_scene_class(void *s) { sunlit_scene_class_init(s); }
static sunlit_status call_scene_class(void *s)
{
    return sunlit_classify_scene(sky_map, sky_ex, s);
}

static void init_sun_fit_params(void *s) { sunlit_sun_fit_params_init(s); }
static sunlit_status call_sun_fit_params(void *s)
{
    sunlit_sun_fit f;
    sunlit_sun_fit_init(&f);
    return sunlit_correct_fit_sun(&where, &when, s, sun_dir, &f);
}

static void init_sun_fit(void *s) { sunlit_sun_fit_init(s); }
static sunlit_status call_sun_fit(void *s)
{
    return sunlit_correct_fit_sun(&where, &when, NULL, sun_dir, s);
}

static void init_sky_type_fit(void *s) { sunlit_sky_type_fit_init(s); }
static sunlit_status call_sky_type_fit(void *s)
{
    double e, a;
    sunlit_direction_to_elevation_azimuth(sun_dir, &e, &a);
    return sunlit_correct_fit_sky_type(sky_map, sky_ex, e, a, s);
}

static void init_reconstruction_params(void *s)
{
    sunlit_reconstruction_params_init(s);
    ((sunlit_reconstruction_params *)s)->cie_type = 12;
}
static sunlit_status call_reconstruction_params(void *s)
{
    sunlit_reconstruction r;
    sunlit_reconstruction_init(&r);
    return sunlit_correct_reconstruct(sky_map, sky_ex, &where, &when, NULL, s, &r, NULL, NULL);
}

static void init_reconstruction(void *s) { sunlit_reconstruction_init(s); }
static sunlit_status call_reconstruction(void *s)
{
    sunlit_reconstruction_params p;
    init_reconstruction_params(&p);
    return sunlit_correct_reconstruct(sky_map, sky_ex, &where, &when, NULL, &p, s, NULL, NULL);
}

/* The reconstruction's optional outputs go through the rule too. */
static sunlit_status call_reconstruction_fit_out(void *s)
{
    sunlit_reconstruction_params p;
    init_reconstruction_params(&p);
    sunlit_reconstruction r;
    sunlit_reconstruction_init(&r);
    return sunlit_correct_reconstruct(sky_map, sky_ex, &where, &when, NULL, &p, &r, s, NULL);
}

static sunlit_status call_reconstruction_daylight_out(void *s)
{
    sunlit_reconstruction_params p;
    init_reconstruction_params(&p);
    sunlit_reconstruction r;
    sunlit_reconstruction_init(&r);
    return sunlit_correct_reconstruct(sky_map, sky_ex, &where, &when, NULL, &p, &r, NULL, s);
}

static void init_sky_pixel(void *s) { sunlit_sky_pixel_init(s); }
static sunlit_status call_sky_pixel(void *s)
{
    double e, a;
    sunlit_direction_to_elevation_azimuth(sun_dir, &e, &a);
    int count = 0;
    return sunlit_correct_suggest_sky_pixels(sky_map, sky_ex, 12, e, a, s, 1, &count);
}

static sunlit_status call_source_array(void *s)
{
    int count = 0;
    return sunlit_correct_scaled_sources(sky_ex, 2.0, s, 1, &count);
}

typedef struct size_case {
    const char *type;
    size_t size;   /* the compiler's sizeof */
    init_fn init;
    call_fn call;
    int output;    /* 1: the call writes the struct (must stay untouched on refusal) */
} size_case;

#define CASE(T, init, call, output) {#T, sizeof(T), init, call, output}

static const size_case cases[] = {
    CASE(sunlit_image_file_info, init_image_file_info, call_image_file_info, 1),
    CASE(sunlit_detect_params, init_detect_params, call_detect_params, 0),
    CASE(sunlit_source, init_source, call_source, 1),
    CASE(sunlit_source, init_source, call_source_array, 1),
    CASE(sunlit_analysis, init_analysis, call_analysis, 1),
    CASE(sunlit_daylight, init_daylight, call_daylight, 1),
    CASE(sunlit_daylight, init_daylight, call_reconstruction_daylight_out, 1),
    CASE(sunlit_sky_render_params, init_sky_render_params, call_sky_render_params, 0),
    CASE(sunlit_sky_render_info, init_sky_render_info, call_sky_render_info, 1),
    CASE(sunlit_brdf_model_params, init_brdf_model_params, call_brdf_model_params, 0),
    CASE(sunlit_datetime, init_datetime, call_datetime_in, 0),
    CASE(sunlit_datetime, init_datetime, call_datetime_out, 1),
    CASE(sunlit_solar_params, init_solar_params, call_solar_params, 0),
    CASE(sunlit_sun_position, init_sun_position, call_sun_position, 1),
    CASE(sunlit_sun_day, init_sun_day, call_sun_day, 1),
    CASE(sunlit_location, init_location, call_location, 1),
    CASE(sunlit_time_zone_offset, init_time_zone_offset, call_time_zone_offset, 1),
    CASE(sunlit_scene_class, init_scene_class, call_scene_class, 1),
    CASE(sunlit_compensation_params, init_compensation_params, call_compensation_params, 0),
    CASE(sunlit_compensation, init_compensation, call_compensation, 1),
    CASE(sunlit_sun_fit_params, init_sun_fit_params, call_sun_fit_params, 0),
    CASE(sunlit_sun_fit, init_sun_fit, call_sun_fit, 1),
    CASE(sunlit_sun_fit, init_sun_fit, call_reconstruction_fit_out, 1),
    CASE(sunlit_sky_type_fit, init_sky_type_fit, call_sky_type_fit, 1),
    CASE(sunlit_sky_pixel, init_sky_pixel, call_sky_pixel, 1),
    CASE(sunlit_reconstruction_params, init_reconstruction_params,
         call_reconstruction_params, 0),
    CASE(sunlit_reconstruction, init_reconstruction, call_reconstruction, 1),
};

#define CASE_COUNT ((int)(sizeof cases / sizeof cases[0]))

/* Room for any public struct, plus 64 bytes beyond it so a "newer header"
 * size never lets the library read or write past the buffer. */
typedef union buffer {
    max_align_t align;
    unsigned char bytes[1024];
} buffer;

static int refused_naming(sunlit_status status, const char *type)
{
    char expected[128];
    snprintf(expected, sizeof expected, "%s.size", type);
    return status == SUNLIT_ERROR_INVALID_ARGUMENT && strstr(sunlit_last_error(), expected);
}

static void refuse_size(const size_case *c, size_t size, const char *what)
{
    buffer b, copy;
    memset(&b, 0x5c, sizeof b);
    c->init(&b);
    memcpy(&b, &size, sizeof size);
    copy = b;
    sunlit_status status = c->call(&b);
    if (!refused_naming(status, c->type))
        printf("  %s with %s size %zu: %s, \"%s\"\n", c->type, what, size,
               sunlit_status_name(status), sunlit_last_error());
    CHECK(refused_naming(status, c->type));
    if (c->output)
        CHECK(memcmp(&b, &copy, sizeof b) == 0);
}

/* The public structs with fields appended after 0.2 (struct_sizes.h). */
static int appended_since_0_2(const char *type)
{
    static const char *const appended[] = {"sunlit_compensation_params", "sunlit_compensation",
                                           "sunlit_reconstruction_params",
                                           "sunlit_reconstruction"};
    for (size_t i = 0; i < sizeof appended / sizeof appended[0]; ++i)
        if (!strcmp(type, appended[i]))
            return 1;
    return 0;
}

static void test_size_rule(void)
{
    for (int i = 0; i < CASE_COUNT; ++i) {
        const size_case *c = &cases[i];
        size_t size = 0, min_size = 0;
        CHECK_OK(sunlit_struct_layout(c->type, &size, &min_size, NULL));
        CHECK(size == c->size);
        /* 0.2 is the one renumbering: every minimum is the whole struct,
         * except for the structs that have had fields appended since, whose
         * minimum is their 0.2 size. */
        CHECK(min_size == c->size || (appended_since_0_2(c->type) && min_size <= c->size));

        /* An older caller passes the minimum: served, its size kept. */
        buffer b;
        memset(&b, 0, sizeof b);
        c->init(&b);
        memcpy(&b, &min_size, sizeof min_size);
        sunlit_status status = c->call(&b);
        if (status != SUNLIT_OK)
            printf("  %s at its minimum size: %s, \"%s\"\n", c->type, sunlit_status_name(status),
                   sunlit_last_error());
        CHECK(status == SUNLIT_OK);
        size_t kept;
        memcpy(&kept, &b, sizeof kept);
        CHECK(kept == min_size);

        refuse_size(c, 0, "a zero");
        refuse_size(c, (size_t)0xdeadbeefcafef00dULL, "a garbage");
        refuse_size(c, min_size - 1, "a too short");
        refuse_size(c, c->size + 8, "a newer header's");
    }
}

/* The message says what to do and which entry point refused. */
static void test_messages(void)
{
    sunlit_detect_params p;
    sunlit_detect_params_init(&p);
    p.size = 0;
    sunlit_extraction *ex = NULL;
    CHECK_STATUS(sunlit_detect(sky_map, &p, &ex), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(ex == NULL);
    CHECK(strstr(sunlit_last_error(), "sunlit_detect") != NULL);
    CHECK(strstr(sunlit_last_error(), "_init") != NULL);
    p.size = sizeof p + 8;
    CHECK_STATUS(sunlit_detect(sky_map, &p, &ex), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "newer header") != NULL);
    /* NULL params stay the defaults; a NULL output is refused by name. */
    CHECK_OK(sunlit_detect(sky_map, NULL, &ex));
    sunlit_extraction_destroy(ex);
    CHECK_STATUS(sunlit_analyze(sky_map, sky_ex, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "sunlit_analysis") != NULL);
}

/* Arrays of results: element 0 sets the stride, every element must agree. */
static void test_arrays(void)
{
    int n = sunlit_extraction_source_count(sky_ex);
    CHECK(n >= 1);
    sunlit_source two[2];
    sunlit_source_init(&two[0]);
    sunlit_source_init(&two[1]);
    two[1].size = 8;
    int count = -1;
    sunlit_source before[2];
    memcpy(before, two, sizeof two);
    if (n >= 2) {
        CHECK_STATUS(sunlit_correct_scaled_sources(sky_ex, 1.0, two, 2, &count),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "element 1") != NULL);
        CHECK(memcmp(before, two, sizeof two) == 0 && count == -1);
    }
    sunlit_sky_pixel pixels[3];
    for (int i = 0; i < 3; ++i)
        sunlit_sky_pixel_init(&pixels[i]);
    pixels[2].size = 0;
    double e, a;
    sunlit_direction_to_elevation_azimuth(sun_dir, &e, &a);
    int found = 0;
    CHECK_OK(sunlit_correct_suggest_sky_pixels(sky_map, sky_ex, 12, e, a, NULL, 0, &found));
    if (found >= 3) {
        CHECK_STATUS(sunlit_correct_suggest_sky_pixels(sky_map, sky_ex, 12, e, a, pixels, 3,
                                                       &count),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "sunlit_sky_pixel") != NULL);
    }
    /* Well-formed arrays are written whole, their sizes kept. */
    pixels[2].size = sizeof pixels[2];
    CHECK_OK(sunlit_correct_suggest_sky_pixels(sky_map, sky_ex, 12, e, a, pixels, 3, &count));
    CHECK(count >= 1 && count <= 3);
    for (int i = 0; i < count; ++i)
        CHECK(pixels[i].size == sizeof pixels[i] && pixels[i].v >= 0.0 && pixels[i].v <= 1.0);
}

/* The exported table is the compiler's layout. */
static void test_layout_table(void)
{
    /* 22 in 0.2; structs added later only add entries (the pytest compares
     * the list with the header's). */
    int structs = sunlit_struct_count();
    CHECK(structs >= 22);
    for (int i = 0; i < structs; ++i) {
        const char *type = sunlit_struct_name(i);
        CHECK(type && strncmp(type, "sunlit_", 7) == 0);
        size_t size = 0, min_size = 0;
        int fields = 0;
        CHECK_OK(sunlit_struct_layout(type, &size, &min_size, &fields));
        CHECK(fields >= 2 && min_size >= sizeof(size_t) && min_size <= size);
        size_t end = 0;
        for (int k = 0; k < fields; ++k) {
            const char *name = NULL;
            size_t offset = 0, field_size = 0;
            CHECK_OK(sunlit_struct_field(type, k, &name, &offset, &field_size));
            if (k == 0)
                CHECK(strcmp(name, "size") == 0 && offset == 0 &&
                      field_size == sizeof(size_t));
            /* Declaration order, no overlap, inside the struct. */
            CHECK(offset >= end && offset + field_size <= size);
            end = offset + field_size;
        }
        CHECK(size - end < 8); /* only tail padding after the last field */
    }
    CHECK(sunlit_struct_name(structs) == NULL && sunlit_struct_name(-1) == NULL);
    size_t size = 0, offset = 0, field_size = 0;
    const char *name = NULL;
    CHECK_STATUS(sunlit_struct_layout("sunlit_nothing", &size, NULL, NULL),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "sunlit_nothing") != NULL);
    CHECK_STATUS(sunlit_struct_layout(NULL, &size, NULL, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_struct_field("sunlit_source", 999, &name, &offset, &field_size),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    /* Spot checks against offsetof. */
    CHECK_OK(sunlit_struct_field("sunlit_source", 17, &name, &offset, &field_size));
    CHECK(strcmp(name, "colour_duv") == 0 && offset == offsetof(sunlit_source, colour_duv));
    CHECK_OK(sunlit_struct_field("sunlit_time_zone_offset", 3, &name, &offset, &field_size));
    CHECK(strcmp(name, "abbreviation") == 0 &&
          offset == offsetof(sunlit_time_zone_offset, abbreviation) &&
          field_size == SUNLIT_TIME_ZONE_ABBREVIATION_SIZE);
    CHECK_OK(sunlit_struct_field("sunlit_sky_type_fit", 2, &name, &offset, &field_size));
    CHECK(strcmp(name, "rms_log_error") == 0 &&
          field_size == SUNLIT_CIE_SKY_TYPE_COUNT * sizeof(double));
}

/* The index of field `name` of struct `type` in the layout table, -1 if
 * it has none. */
static int field_index(const char *type, const char *name)
{
    int fields = 0;
    if (sunlit_struct_layout(type, NULL, NULL, &fields) != SUNLIT_OK)
        return -1;
    for (int k = 0; k < fields; ++k) {
        const char *found = NULL;
        if (sunlit_struct_field(type, k, &found, NULL, NULL) == SUNLIT_OK &&
            strcmp(found, name) == 0)
            return k;
    }
    return -1;
}

/* Each field's kind is its type's, as the compiler sees it: spot checks of
 * every kind, then the whole table's consistency with the sizes. */
static void test_field_types(void)
{
    sunlit_field_kind kind = SUNLIT_FIELD_POINTER;
    size_t element_size = 0, element_count = 0;
    const char *enum_name = "unset";
#define FIELD_TYPE(type, index)                                                         \
    CHECK_OK(sunlit_struct_field_type(type, index, &kind, &element_size, &element_count, \
                                      &enum_name))
    FIELD_TYPE("sunlit_render_params", 0); /* size */
    CHECK(kind == SUNLIT_FIELD_UNSIGNED && element_size == sizeof(size_t) &&
          element_count == 1 && enum_name == NULL);
    FIELD_TYPE("sunlit_device_params", 1); /* thread_count */
    CHECK(kind == SUNLIT_FIELD_SIGNED && element_size == sizeof(int) && element_count == 1);
    FIELD_TYPE("sunlit_source", 1); /* direction[3] */
    CHECK(kind == SUNLIT_FIELD_FLOAT && element_size == sizeof(double) && element_count == 3);
    FIELD_TYPE("sunlit_time_zone_offset",
               field_index("sunlit_time_zone_offset", "abbreviation"));
    CHECK(kind == SUNLIT_FIELD_CHAR && element_size == 1 &&
          element_count == SUNLIT_TIME_ZONE_ABBREVIATION_SIZE);
    FIELD_TYPE("sunlit_time_zone_offset", field_index("sunlit_time_zone_offset", "kind"));
    CHECK(kind == SUNLIT_FIELD_ENUM && element_size == sizeof(sunlit_local_time_kind) &&
          enum_name && strcmp(enum_name, "sunlit_local_time_kind") == 0);
    FIELD_TYPE("sunlit_analysis", field_index("sunlit_analysis", "warnings")); /* flags */
    CHECK(kind == SUNLIT_FIELD_UNSIGNED && element_size == sizeof(unsigned));
    /* The field that was an int: an enum now, the same size. */
    const char *name = NULL;
    int sampler = field_index("sunlit_render_params", "sampler");
    CHECK_OK(sunlit_struct_field("sunlit_render_params", sampler, &name, NULL, NULL));
    CHECK(name && strcmp(name, "sampler") == 0);
    FIELD_TYPE("sunlit_render_params", sampler);
    CHECK(kind == SUNLIT_FIELD_ENUM && strcmp(enum_name, "sunlit_sampler") == 0 &&
          element_size == sizeof(int));
    /* Pointers, of a handle and of caller data. */
    FIELD_TYPE("sunlit_material_params", field_index("sunlit_material_params", "base"));
    CHECK(kind == SUNLIT_FIELD_POINTER && element_size == sizeof(void *) && element_count == 1);
    /* Every field: element size x count is the field's size, and only an
     * enum field names an enum. */
    for (int i = 0; i < sunlit_struct_count(); ++i) {
        const char *type = sunlit_struct_name(i);
        int fields = 0;
        CHECK_OK(sunlit_struct_layout(type, NULL, NULL, &fields));
        for (int k = 0; k < fields; ++k) {
            size_t field_size = 0;
            CHECK_OK(sunlit_struct_field(type, k, NULL, NULL, &field_size));
            FIELD_TYPE(type, k);
            CHECK(element_size * element_count == field_size);
            CHECK(kind >= SUNLIT_FIELD_SIGNED && kind <= SUNLIT_FIELD_ENUM);
            CHECK((kind == SUNLIT_FIELD_ENUM) == (enum_name != NULL));
        }
    }
#undef FIELD_TYPE
    /* Refusals name what was wrong; outputs may be NULL. */
    CHECK_OK(sunlit_struct_field_type("sunlit_source", 1, NULL, NULL, NULL, NULL));
    CHECK_STATUS(sunlit_struct_field_type("sunlit_source", -1, &kind, NULL, NULL, NULL),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "-1") != NULL);
    CHECK_STATUS(sunlit_struct_field_type("sunlit_source", 999, &kind, NULL, NULL, NULL),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_struct_field_type(NULL, 0, &kind, NULL, NULL, NULL),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_struct_field_type("sunlit_nothing", 0, &kind, NULL, NULL, NULL),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "sunlit_nothing") != NULL);
}

/* The enum table holds the compiled constants. */
static void test_enum_table(void)
{
    int enums = sunlit_enum_count();
    CHECK(enums >= 35);
    for (int i = 0; i < enums; ++i) {
        const char *type = sunlit_enum_name(i);
        CHECK(type && strncmp(type, "sunlit_", 7) == 0);
        size_t size = 0;
        int constants = 0;
        CHECK_OK(sunlit_enum_layout(type, &size, &constants));
        CHECK(size == sizeof(int) && constants >= 2);
        for (int k = 0; k < constants; ++k) {
            const char *name = NULL;
            int64_t value = -1;
            CHECK_OK(sunlit_enum_constant(type, k, &name, &value));
            CHECK(name && strncmp(name, "SUNLIT_", 7) == 0);
            CHECK(value >= 0 && value <= INT32_MAX);
        }
    }
    CHECK(sunlit_enum_name(enums) == NULL && sunlit_enum_name(-1) == NULL);
    /* Spot checks against the constants themselves. */
    const char *name = NULL;
    int64_t value = 0;
    int constants = 0;
    CHECK_OK(sunlit_enum_layout("sunlit_status", NULL, &constants));
    CHECK_OK(sunlit_enum_constant("sunlit_status", constants - 1, &name, &value));
    CHECK(strcmp(name, "SUNLIT_ERROR_BUSY") == 0 && value == SUNLIT_ERROR_BUSY && value == 9);
    CHECK(strcmp(sunlit_status_name(SUNLIT_ERROR_BUSY), "SUNLIT_ERROR_BUSY") == 0);
    CHECK_OK(sunlit_enum_constant("sunlit_sampler", 1, &name, &value));
    CHECK(strcmp(name, "SUNLIT_SAMPLER_SOBOL") == 0 && value == SUNLIT_SAMPLER_SOBOL);
    CHECK_OK(sunlit_enum_constant("sunlit_math_operation", 1, &name, &value));
    CHECK(strcmp(name, "SUNLIT_MATH_SUBTRACT") == 0 && value == 1); /* implicit values */
    CHECK_OK(sunlit_enum_constant("sunlit_warning", 1, &name, &value));
    CHECK(value == SUNLIT_WARN_NEGATIVE_PIXELS && value == 2); /* a flag */
    CHECK_STATUS(sunlit_enum_layout("sunlit_nothing", NULL, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "sunlit_nothing") != NULL);
    CHECK_STATUS(sunlit_enum_layout(NULL, NULL, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_enum_constant("sunlit_status", constants, &name, &value),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_enum_constant("sunlit_status", -1, &name, &value),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_OK(sunlit_enum_constant("sunlit_status", 0, NULL, NULL));
}

int main(void)
{
    if (setup()) {
        test_size_rule();
        test_messages();
        test_arrays();
    }
    test_layout_table();
    test_field_types();
    test_enum_table();
    sunlit_extraction_destroy(sky_ex);
    sunlit_image_destroy(sky_map);
    return check_report("test_structs");
}
