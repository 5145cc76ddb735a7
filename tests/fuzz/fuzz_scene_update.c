/*
 * fuzz_scene_update.c — what fuzz_scene does not reach: materials of
 * tabular BRDFs, an environment built with an extraction detected on
 * arbitrary pixels, and a scene changed between two commits. The bytes
 * become:
 *   1. up to 3 materials of every type; a TABLE material takes one of four
 *      tables prepared once (a flat one, a narrow lobe of 1e6 over 1, one
 *      far from reciprocal so the material samples by the mixture, one of
 *      zeros with a node at SUNLIT_BRDF_MAX_VALUE) or a table of 1..3 x
 *      2..3 x 1..2 nodes whose axes and values come from the input (most
 *      such tables are refused; those that load are prepared);
 *   2. a mesh with up to 3 instances and up to 2 lamps (fuzz_scene's
 *      readers, fuzz_scene_input.h);
 *   3. optionally, a map of 4 x 2 to 64 x 32 (a sky value, up to 3 bright
 *      spots of 1 to 3 x 3 pixels, up to 3 pixels set to any value),
 *      sunlit_detect on it with up to four of its parameters from the
 *      input, and sunlit_environment_create from the map and that
 *      extraction (rotation, strength, use_extraction, source_scale from
 *      the input, an invalid use_extraction among them);
 *   4. commit and a 4 x 4 render of 1 sample, its passes checked;
 *   5. up to 6 changes: a mesh replaced, an instance moved, added or
 *      removed, a mesh removed, a material or a lamp replaced, a lamp
 *      removed, the environment dropped, on valid ids and on ids that do
 *      not exist;
 *   6. commit and render again, checked the same way.
 * The numbers are fuzz_scene's (a table of extremes, sixteenths, raw
 * floats). Every refusal must come with a message.
 */
#include "fuzz_scene_input.h"

/* ---- tables ------------------------------------------------------------------ */

#define PREPARED_TABLES 4

/* Table k of the prepared ones (see the top), made on first use; NULL if
 * the library refused it (then the input's TABLE material is refused). */
static const sunlit_brdf *prepared_table(int k)
{
    static sunlit_brdf *tables[PREPARED_TABLES];
    static int made[PREPARED_TABLES];
    if (made[k])
        return tables[k];
    made[k] = 1;
    enum { NS = 3, NT = 4, NP = 3 };
    double sigma[NS], theta[NT], phi[NP];
    if (sunlit_brdf_default_axes(NS, NT, NP, sigma, theta, phi) != SUNLIT_OK ||
        sunlit_brdf_create(NS, sigma, NT, theta, NP, phi, &tables[k]) != SUNLIT_OK)
        return tables[k] = NULL;
    double values[NS * NT * NP * 3];
    for (int i = 0; i < NS; ++i)
        for (int j = 0; j < NT; ++j)
            for (int l = 0; l < NP; ++l) {
                double v;
                switch (k) {
                case 0: v = 1.0; break;                              /* white Lambertian */
                case 1: v = j == 0 ? 1e6 : 1.0; break;               /* a mirror-like lobe */
                case 2: v = i == 0 ? 100.0 : 0.01; break;            /* far from reciprocal */
                default: v = (i + j + l) == 0 ? SUNLIT_BRDF_MAX_VALUE : 0.0; break;
                }
                double *rgb = values + 3 * ((i * NT + j) * NP + l);
                rgb[0] = rgb[1] = rgb[2] = v;
            }
    if (sunlit_brdf_set_values(tables[k], values, sizeof values / sizeof *values) !=
        SUNLIT_OK) {
        sunlit_brdf_destroy(tables[k]);
        tables[k] = NULL;
    }
    return tables[k];
}

/* Evenly spaced nodes over [0, top], one of them replaced by an input
 * number when `replace` says so (mostly refused: out of range or out of
 * order). A single node is 0. */
static void axis(reader *r, int n, double top, int replace, double *out)
{
    for (int k = 0; k < n; ++k)
        out[k] = n > 1 ? top * k / (n - 1) : 0.0;
    if (replace)
        out[next_byte(r) % n] = next_number(r);
}

/* A table from the input (caller destroys), or NULL where it was refused. */
static sunlit_brdf *input_table(reader *r)
{
    uint8_t shape = next_byte(r);
    int ns = 1 + shape % 3, nt = 2 + (shape >> 2) % 2, np = 1 + (shape >> 3) % 2;
    double sigma[3], theta[3], phi[2];
    axis(r, ns, 90.0, shape & 0x10, sigma);
    axis(r, nt, 180.0, shape & 0x20, theta);
    axis(r, np, 180.0, shape & 0x40, phi);
    sunlit_brdf *table = NULL;
    sunlit_status s = sunlit_brdf_create(ns, sigma, nt, theta, np, phi, &table);
    trap_unless_clean(s);
    if (s != SUNLIT_OK)
        return NULL;
    double values[3 * 3 * 2 * 3];
    size_t count = (size_t)ns * nt * np * 3;
    for (size_t i = 0; i < count; ++i)
        values[i] = next_number(r);
    s = sunlit_brdf_set_values(table, values, count);
    trap_unless_clean(s);
    if (s != SUNLIT_OK) {
        sunlit_brdf_destroy(table);
        return NULL;
    }
    return table;
}

/* ---- materials --------------------------------------------------------------- */

/* A material from the input (caller destroys), over `previous` as base and
 * second, or NULL where it was refused. */
static sunlit_material *input_material(reader *r, const sunlit_material *previous)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = (sunlit_material_type)(next_byte(r) % 8);
    sunlit_brdf *own = NULL;
    if (p.type == SUNLIT_MATERIAL_TABLE) {
        int pick = next_byte(r) % (PREPARED_TABLES + 2); /* the last: none */
        if (pick < PREPARED_TABLES)
            p.table = prepared_table(pick);
        else if (pick == PREPARED_TABLES)
            p.table = own = input_table(r);
    }
    read_material_fields(r, &p);
    p.base = previous;
    p.second = previous;
    sunlit_material *m = NULL;
    sunlit_status s = sunlit_material_create(&p, &m);
    trap_unless_clean(s);
    /* The material retains its table: the handle can go now. */
    sunlit_brdf_destroy(own);
    return s == SUNLIT_OK ? m : NULL;
}

/* ---- the scene's parts, with the ids they got ---------------------------------- */

#define MAX_IDS 8

typedef struct ids {
    int mesh[MAX_IDS], mesh_count;
    int instance[MAX_IDS], instance_count;
    int lamp[MAX_IDS], lamp_count;
    int material_count;
} ids;

/* One of `count` ids, or (one pick in four past them) an id that exists
 * nowhere. */
static int pick_id(reader *r, const int *list, int count)
{
    int k = next_byte(r) % (count + 1 + (count + 2) / 3);
    if (k < count)
        return list[k];
    return k == count ? -1 : 1000 + k;
}

static void add_materials(reader *r, sunlit_scene *scene, ids *got)
{
    int count = next_byte(r) % 4;
    sunlit_material *previous = NULL;
    for (int k = 0; k < count; ++k) {
        sunlit_material *m = input_material(r, previous);
        if (!m)
            continue;
        int index;
        sunlit_status s = sunlit_scene_add_material(scene, m, &index);
        trap_unless_clean(s);
        if (s == SUNLIT_OK)
            ++got->material_count;
        sunlit_material_destroy(previous);
        previous = m;
    }
    sunlit_material_destroy(previous);
}

static void add_instance(reader *r, sunlit_scene *scene, int mesh, ids *got)
{
    double m[16];
    transform(r, m);
    int id;
    sunlit_status s = sunlit_scene_add_instance(scene, mesh, m, &id);
    trap_unless_clean(s);
    if (s == SUNLIT_OK && got->instance_count < MAX_IDS)
        got->instance[got->instance_count++] = id;
}

static void add_mesh(reader *r, sunlit_scene *scene, ids *got)
{
    mesh_input m;
    read_mesh(r, &m);
    int mesh;
    sunlit_status s = sunlit_scene_add_mesh(scene, &m.p, &mesh);
    trap_unless_clean(s);
    if (s != SUNLIT_OK)
        return;
    got->mesh[got->mesh_count++] = mesh;
    int instances = next_byte(r) % 4;
    for (int k = 0; k < instances; ++k)
        add_instance(r, scene, mesh, got);
}

static void add_lamps(reader *r, sunlit_scene *scene, ids *got)
{
    int count = next_byte(r) % 3;
    for (int k = 0; k < count; ++k) {
        sunlit_lamp_params p;
        read_lamp(r, &p);
        int id;
        sunlit_status s = sunlit_scene_add_lamp(scene, &p, &id);
        trap_unless_clean(s);
        if (s == SUNLIT_OK && got->lamp_count < MAX_IDS)
            got->lamp[got->lamp_count++] = id;
    }
}

/* ---- the extracted environment ---------------------------------------------------- */

static void set_pixel(float *rgb, int w, int h, int x, int y, float v)
{
    if (x < 0 || y < 0 || x >= w || y >= h)
        return;
    float *p = rgb + 3 * ((size_t)y * w + x);
    p[0] = p[1] = p[2] = v;
}

/* The map of step 3, or NULL where it was refused. */
static sunlit_image *input_map(reader *r)
{
    /* From the smallest map detection takes to one whose 45-degree
     * segments (8 x 8 pixels) let a single pixel pass the default T1 of 30
     * times their mean. */
    static const int sizes[5][2] = {{4, 2}, {8, 4}, {16, 8}, {32, 16}, {64, 32}};
    const int *size = sizes[next_byte(r) % 5];
    const int w = size[0], h = size[1];
    float rgb[64 * 32 * 3];
    float sky = (float)next_number(r);
    for (int i = 0; i < w * h; ++i)
        set_pixel(rgb, w, h, i % w, i / w, sky);
    int spots = next_byte(r) % 4;
    for (int k = 0; k < spots; ++k) {
        int x = next_byte(r) % w, y = next_byte(r) % h, side = 1 + next_byte(r) % 3;
        float v = (float)next_number(r);
        for (int dy = 0; dy < side; ++dy)
            for (int dx = 0; dx < side; ++dx)
                set_pixel(rgb, w, h, (x + dx) % w, y + dy, v);
    }
    int singles = next_byte(r) % 4;
    for (int k = 0; k < singles; ++k) {
        int i = (next_byte(r) | next_byte(r) << 8) % (w * h);
        float *p = rgb + 3 * (size_t)i;
        for (int c = 0; c < 3; ++c)
            p[c] = (float)next_number(r);
    }
    sunlit_image *image = NULL;
    sunlit_status s = sunlit_image_create_from_buffer(w, h, 3, 0, 0, rgb, &image);
    trap_unless_clean(s);
    return s == SUNLIT_OK ? image : NULL;
}

static void set_extracted_environment(reader *r, sunlit_scene *scene)
{
    if (!(next_byte(r) & 1))
        return;
    sunlit_image *map = input_map(r);
    if (!map)
        return;
    sunlit_detect_params dp;
    sunlit_detect_params_init(&dp);
    uint8_t fields = next_byte(r);
    if (fields & 1)
        dp.radius_deg = next_number(r);
    if (fields & 2)
        dp.t1_factor = next_number(r);
    if (fields & 4)
        dp.t3_factor = next_number(r);
    if (fields & 8)
        dp.hemisphere_factor = next_number(r);
    sunlit_extraction *extraction = NULL;
    sunlit_status s = sunlit_detect(map, &dp, &extraction);
    trap_unless_clean(s);
    sunlit_environment_params ep;
    sunlit_environment_params_init(&ep);
    sunlit_environment_rotation_z(next_number(r), ep.rotation);
    ep.strength = next_number(r);
    ep.use_extraction = next_byte(r) % 3; /* 2: neither 0 nor 1 */
    ep.source_scale = next_number(r);
    sunlit_environment *env = NULL;
    s = sunlit_environment_create(map, extraction, &ep, &env);
    trap_unless_clean(s);
    sunlit_extraction_destroy(extraction);
    sunlit_image_destroy(map);
    if (s != SUNLIT_OK)
        return;
    trap_unless_clean(sunlit_scene_set_environment(scene, env));
    sunlit_environment_destroy(env);
}

/* ---- changes between commits ------------------------------------------------------- */

static void forget(int *list, int *count, int id)
{
    for (int k = 0; k < *count; ++k)
        if (list[k] == id) {
            list[k] = list[--*count];
            return;
        }
}

static void change(reader *r, sunlit_scene *scene, ids *got)
{
    sunlit_status s = SUNLIT_OK;
    switch (next_byte(r) % 9) {
    case 0: { /* the mesh replaced, its instances kept */
        int mesh = pick_id(r, got->mesh, got->mesh_count);
        mesh_input m;
        read_mesh(r, &m);
        s = sunlit_scene_replace_mesh(scene, mesh, &m.p);
        break;
    }
    case 1: { /* an instance moved */
        int instance = pick_id(r, got->instance, got->instance_count);
        double m[16];
        transform(r, m);
        s = sunlit_scene_set_instance_transform(scene, instance, m);
        break;
    }
    case 2: /* one more instance */
        add_instance(r, scene, pick_id(r, got->mesh, got->mesh_count), got);
        break;
    case 3: {
        int instance = pick_id(r, got->instance, got->instance_count);
        s = sunlit_scene_remove_instance(scene, instance);
        if (s == SUNLIT_OK)
            forget(got->instance, &got->instance_count, instance);
        break;
    }
    case 4: { /* a mesh and its instances removed (their ids too) */
        int mesh = pick_id(r, got->mesh, got->mesh_count);
        s = sunlit_scene_remove_mesh(scene, mesh);
        if (s == SUNLIT_OK) {
            forget(got->mesh, &got->mesh_count, mesh);
            got->instance_count = 0; /* one mesh: all of them were its */
        }
        break;
    }
    case 5: { /* a material replaced (or an index past the list) */
        int index = next_byte(r) % (got->material_count + 2) - 1;
        sunlit_material *m = input_material(r, NULL);
        if (m) {
            s = sunlit_scene_set_material(scene, index, m);
            sunlit_material_destroy(m);
        }
        break;
    }
    case 6: {
        int lamp = pick_id(r, got->lamp, got->lamp_count);
        sunlit_lamp_params p;
        read_lamp(r, &p);
        s = sunlit_scene_set_lamp(scene, lamp, &p);
        break;
    }
    case 7: {
        int lamp = pick_id(r, got->lamp, got->lamp_count);
        s = sunlit_scene_remove_lamp(scene, lamp);
        if (s == SUNLIT_OK)
            forget(got->lamp, &got->lamp_count, lamp);
        break;
    }
    default: /* black, no parallel lights */
        s = sunlit_scene_set_environment(scene, NULL);
        break;
    }
    trap_unless_clean(s);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sunlit_device *device = fuzz_scene_device();
    if (!device)
        return 0;
    reader r = {data, size, 0};
    sunlit_scene *scene = NULL;
    if (sunlit_scene_create(device, &scene) != SUNLIT_OK)
        return 0;
    ids got;
    memset(&got, 0, sizeof got);
    add_materials(&r, scene, &got);
    add_mesh(&r, scene, &got);
    add_lamps(&r, scene, &got);
    set_extracted_environment(&r, scene);
    sunlit_status s = sunlit_scene_commit(scene);
    trap_unless_clean(s);
    if (s == SUNLIT_OK)
        render_and_check(&r, scene);
    int changes = next_byte(&r) % 7;
    for (int k = 0; k < changes; ++k)
        change(&r, scene, &got);
    s = sunlit_scene_commit(scene);
    trap_unless_clean(s);
    if (s == SUNLIT_OK)
        render_and_check(&r, scene);
    sunlit_scene_destroy(scene);
    return 0;
}
