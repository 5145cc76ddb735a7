/*
 * api.c — the public side of the materials: parameters checked once at
 * create, directions checked per call, then the float fast path of
 * material.c.
 */
#include "material.h"
#include "../brdf/brdf.h"
#include "../shading/shading.h"

#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#define MAX_DEPTH 8

/* A material tree: the node the tracer reads, its deep-copied children,
 * and a reference count on the root (sunlit_material_retain / _release;
 * 1 at creation). Every TABLE node holds a reference on its sunlit_brdf,
 * dropped when the node is freed. */
struct sunlit_material {
    sunlit__material node;
    sunlit_material *child[2];
    int depth;
    atomic_int references;
};

void sunlit_material_params_init(sunlit_material_params *params)
{
    if (!params)
        return;
    memset(params, 0, sizeof *params);
    params->size = sizeof *params;
    params->type = SUNLIT_MATERIAL_LAMBERT;
    for (int c = 0; c < 3; ++c) {
        params->color_rgb[c] = 0.8;
        params->tint_rgb[c] = 1.0;
    }
    params->roughness = 0.2;
    params->ior = 1.5;
    sunlit_metal_ior(SUNLIT_METAL_ALUMINIUM, params->ior_n, params->ior_k);
    params->mix_weight = 0.5;
    params->color_input = params->tint_input = params->roughness_input = -1;
    params->mix_weight_input = params->emission_input = -1;
    params->normal_input = params->alpha_input = -1;
    for (int c = 0; c < 3; ++c)
        params->reflection_tint_rgb[c] = 1.0;
    params->tangent_input = params->node_normal_input = -1;
    params->anisotropy_aspect = 1.0;
}

void sunlit_material_sample_init(sunlit_material_sample *sample)
{
    if (!sample)
        return;
    memset(sample, 0, sizeof *sample);
    sample->size = sizeof *sample;
}

sunlit_status sunlit_metal_ior(sunlit_metal metal, double n[3], double k[3])
{
    /* R, G, B. Aluminium, gold, silver, copper at about 650, 550, 450 nm:
     * Rakic 1995 (Applied Optics 34(22), aluminium) and Johnson & Christy
     * 1972 (Phys. Rev. B 6(12)) as tabulated by refractiveindex.info,
     * rounded: the brdf CLI's presets (native/cli/cmd_brdf.c). Chromium:
     * Palik's "Handbook of Optical Constants of Solids" (1985) spectral
     * data as distributed with Mitsuba 0.5 (data/ior/Cr.eta.spd, Cr.k.spd)
     * reduced to linear Rec.709 R, G, B by Tungsten
     * (src/core/bsdfs/ComplexIorData.hpp), rounded. */
    static const double table[5][6] = {
        {1.50, 0.96, 0.62, 7.60, 6.70, 5.50}, /* aluminium */
        {4.37, 2.92, 1.65, 5.21, 4.23, 3.75}, /* chromium */
        {0.18, 0.42, 1.37, 3.42, 2.35, 1.77}, /* gold */
        {0.15, 0.12, 0.14, 4.20, 3.30, 2.50}, /* silver */
        {0.27, 1.00, 1.20, 3.60, 2.60, 2.40}, /* copper */
    };
    if (!n || !k || (int)metal < 0 || (int)metal > 4)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_metal_ior: unknown metal %d or NULL output", (int)metal);
    for (int c = 0; c < 3; ++c) {
        n[c] = table[metal][c];
        k[c] = table[metal][3 + c];
    }
    return SUNLIT_OK;
}

static void destroy_tree(sunlit_material *m)
{
    if (!m)
        return;
    destroy_tree(m->child[0]);
    destroy_tree(m->child[1]);
    if (m->node.kind == SUNLIT__MAT_TABLE)
        sunlit_brdf_release((sunlit_brdf *)m->node.table);
    free((void *)m->node.coat_grid);
    sunlit_shader_release((sunlit_shader *)m->node.shader);
    free(m);
}

void sunlit_material_retain(sunlit_material *material)
{
    if (material)
        atomic_fetch_add_explicit(&material->references, 1, memory_order_relaxed);
}

void sunlit_material_release(sunlit_material *material)
{
    if (!material)
        return;
    /* acq_rel: every holder's use happens before the free. */
    if (atomic_fetch_sub_explicit(&material->references, 1, memory_order_acq_rel) != 1)
        return;
    destroy_tree(material);
}

void sunlit_material_destroy(sunlit_material *material)
{
    sunlit_material_release(material);
}

static sunlit_material *clone(const sunlit_material *m)
{
    sunlit_material *c = sunlit__calloc_array(1, sizeof *c, "material");
    if (!c)
        return NULL;
    c->node = m->node;
    c->depth = m->depth;
    atomic_init(&c->references, 1);
    c->child[0] = c->child[1] = NULL;
    if (c->node.kind == SUNLIT__MAT_TABLE)
        sunlit_brdf_retain((sunlit_brdf *)c->node.table);
    /* A child is never a root: its copy reads the program of the tree it
     * joins. */
    c->node.shader = NULL;
    c->node.normal_input = c->node.alpha_input = -1;
    if (m->node.coat_grid) {
        size_t bytes = sizeof(float) * SUNLIT__COAT_GRID * SUNLIT__COAT_GRID_ROW;
        float *grid = malloc(bytes);
        if (!grid) {
            c->node.coat_grid = NULL;
            destroy_tree(c);
            return NULL;
        }
        memcpy(grid, m->node.coat_grid, bytes);
        c->node.coat_grid = grid;
    }
    for (int k = 0; k < 2; ++k)
        if (m->child[k]) {
            c->child[k] = clone(m->child[k]);
            if (!c->child[k]) {
                destroy_tree(c);
                return NULL;
            }
        }
    c->node.base = c->child[0] ? &c->child[0]->node : NULL;
    c->node.second = c->child[1] ? &c->child[1]->node : NULL;
    return c;
}

static int in_range(double x, double lo, double hi)
{
    return x >= lo && x <= hi; /* false for NaN */
}

#define FN "sunlit_material_create"

static sunlit_status check_unit_rgb(const double rgb[3], const char *name)
{
    for (int c = 0; c < 3; ++c)
        if (!in_range(rgb[c], 0.0, 1.0))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": %s[%d] = %g, expected [0, 1]", name, c, rgb[c]);
    return SUNLIT_OK;
}

/* Every register the tree reads exists in the root's program, and at most
 * SUNLIT__MAX_BOUND_NODES nodes read registers (their per-hit copies live
 * on the tracer's stack). */
static int count_bound(const sunlit_material *m)
{
    if (!m || !m->node.bound)
        return 0;
    return 1 + count_bound(m->child[0]) + count_bound(m->child[1]);
}

static int largest_register(const sunlit_material *m)
{
    if (!m)
        return -1;
    int top = -1;
    for (int k = 0; k < SUNLIT__INPUT_FIELDS; ++k)
        if (m->node.input[k] > top)
            top = m->node.input[k];
    int a = largest_register(m->child[0]), b = largest_register(m->child[1]);
    return a > top ? (b > a ? b : a) : (b > top ? b : top);
}

/* Mark the diffuse nodes of the tree bound (and their ancestors); 1 when
 * the subtree has one. */
static int mark_diffuse(sunlit_material *m)
{
    if (!m)
        return 0;
    int found = m->node.kind == SUNLIT__MAT_LAMBERT || m->node.kind == SUNLIT__MAT_DISNEY_DIFFUSE;
    found |= mark_diffuse(m->child[0]);
    found |= mark_diffuse(m->child[1]);
    if (found)
        m->node.bound = 1;
    return found;
}

static sunlit_status check_registers(const sunlit_material *m, const sunlit_shader *shader)
{
    int top = largest_register(m);
    if (top >= shader->register_count)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": the material reads register %d, past the shader's %d", top,
                            shader->register_count);
    int bound = count_bound(m);
    if (bound > SUNLIT__MAX_BOUND_NODES)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": %d nodes read registers, at most %d may", bound,
                            SUNLIT__MAX_BOUND_NODES);
    return SUNLIT_OK;
}

sunlit_status sunlit_material_create(const sunlit_material_params *params,
                                     sunlit_material **out)
{
    if (!out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, FN ": NULL output");
    *out = NULL;
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    sunlit_status status = sunlit__struct_in(&p, sizeof p, params,
                                             SUNLIT__MIN_SIZE(sunlit_material_params),
                                             "sunlit_material_params", FN);
    if (status != SUNLIT_OK)
        return status;
    if ((int)p.type < 0 || (int)p.type > SUNLIT_MATERIAL_HOLDOUT)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, FN ": unknown type %d", (int)p.type);
    for (int c = 0; c < 3; ++c)
        if (!in_range(p.emission_rgb[c], 0.0, 1e30))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": emission_rgb[%d] = %g, expected finite and >= 0", c,
                                p.emission_rgb[c]);
    if (p.emission_two_sided != 0 && p.emission_two_sided != 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": emission_two_sided = %d, expected 0 or 1",
                            p.emission_two_sided);
    int rough = p.type == SUNLIT_MATERIAL_CONDUCTOR || p.type == SUNLIT_MATERIAL_DIELECTRIC ||
                p.type == SUNLIT_MATERIAL_COAT || p.type == SUNLIT_MATERIAL_DISNEY_DIFFUSE;
    if (p.type == SUNLIT_MATERIAL_CONDUCTOR &&
        ((int)p.fresnel_schlick < 0 || (int)p.fresnel_schlick > (int)SUNLIT_FRESNEL_PRINCIPLED_3X))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": fresnel_schlick = %d, expected a sunlit_fresnel_model (0 .. 2)",
                            (int)p.fresnel_schlick);
    if (p.type == SUNLIT_MATERIAL_CONDUCTOR && p.fresnel_schlick == SUNLIT_FRESNEL_PRINCIPLED_3X &&
        !(p.ior > 1.0 && p.ior <= 4.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": ior = %g, expected (1, 4] for the Cycles 3.x Fresnel", p.ior);
    if (rough && !(p.roughness == 0.0 || in_range(p.roughness, 1e-3, 1.0)))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": roughness (GGX alpha) = %g, expected 0 (smooth) or "
                            "[0.001, 1]",
                            p.roughness);
    int glass = p.type == SUNLIT_MATERIAL_DIELECTRIC || p.type == SUNLIT_MATERIAL_THIN_GLASS ||
                p.type == SUNLIT_MATERIAL_COAT;
    if (glass && !(p.ior > 1.0 && p.ior <= 4.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, FN ": ior = %g, expected (1, 4]",
                            p.ior);
    int tinted = glass; /* dielectric, thin glass and coat use the tint */
    if ((p.type == SUNLIT_MATERIAL_LAMBERT || p.type == SUNLIT_MATERIAL_DISNEY_DIFFUSE ||
         p.type == SUNLIT_MATERIAL_SHEEN_3X ||
         (p.type == SUNLIT_MATERIAL_CONDUCTOR && p.fresnel_schlick)) &&
        (status = check_unit_rgb(p.color_rgb, "color_rgb")) != SUNLIT_OK)
        return status;
    if (tinted && (status = check_unit_rgb(p.tint_rgb, "tint_rgb")) != SUNLIT_OK)
        return status;
    if (p.type == SUNLIT_MATERIAL_COAT) {
        if ((status = check_unit_rgb(p.reflection_tint_rgb, "reflection_tint_rgb")) != SUNLIT_OK)
            return status;
        if (p.coat_layering != 0 && p.coat_layering != 1)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": coat_layering = %d, expected 0 (reciprocal) or 1 "
                                "(Cycles 4)",
                                p.coat_layering);
    }
    if (p.type == SUNLIT_MATERIAL_CONDUCTOR && !p.fresnel_schlick)
        for (int c = 0; c < 3; ++c)
            if (!in_range(p.ior_n[c], 0.0, 100.0) || !in_range(p.ior_k[c], 0.0, 100.0))
                return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                    FN ": ior_n, ior_k [%d] = %g, %g, expected [0, 100]", c,
                                    p.ior_n[c], p.ior_k[c]);
    int pair = p.type == SUNLIT_MATERIAL_MIX || p.type == SUNLIT_MATERIAL_ADD;
    if (p.type == SUNLIT_MATERIAL_COAT || pair) {
        if (!p.base || (pair && !p.second))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": %s needs %s", p.type == SUNLIT_MATERIAL_COAT ? "a coat"
                                                                                   : "a mix",
                                p.type == SUNLIT_MATERIAL_COAT ? "a base" : "base and second");
        if (p.type == SUNLIT_MATERIAL_COAT && !p.base->node.opaque)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": a coat's base must be opaque (Lambert, conductor, table, "
                                "coat, or a mix of those), not a transmitting material");
        double most = p.type == SUNLIT_MATERIAL_ADD ? SUNLIT__MAX_ADD_SCALE : 1.0;
        if (pair && !in_range(p.mix_weight, 0.0, most))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": mix_weight = %g, expected [0, %g]", p.mix_weight, most);
        int depth = p.base->depth;
        if (p.second && p.second->depth > depth)
            depth = p.second->depth;
        if (depth + 1 > MAX_DEPTH)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": materials nest at most %d levels", MAX_DEPTH);
    }
    if (p.type == SUNLIT_MATERIAL_TABLE) {
        if (!p.table)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, FN ": a table needs `table`");
        if (!sunlit__brdf_sampler_ready(p.table))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": the table's sampling tables are stale; call "
                                "sunlit_brdf_prepare first");
    }

    const int inputs[SUNLIT__INPUT_FIELDS] = {p.color_input,      p.tint_input,
                                              p.roughness_input,  p.mix_weight_input,
                                              p.emission_input,   p.tangent_input,
                                              p.node_normal_input};
    static const char *input_names[SUNLIT__INPUT_FIELDS] = {
        "color_input",    "tint_input",    "roughness_input",  "mix_weight_input",
        "emission_input", "tangent_input", "node_normal_input"};
    for (int k = 0; k < SUNLIT__INPUT_FIELDS; ++k)
        if (inputs[k] < -1 || inputs[k] >= SUNLIT__MAX_REGISTERS)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": %s = %d, expected -1 (none) or a register 0 .. %d",
                                input_names[k], inputs[k], SUNLIT__MAX_REGISTERS - 1);
    if (p.normal_input < -1 || p.alpha_input < -1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": normal_input %d, alpha_input %d: expected -1 or a register",
                            p.normal_input, p.alpha_input);
    int anisotropic = p.type == SUNLIT_MATERIAL_CONDUCTOR || p.type == SUNLIT_MATERIAL_COAT;
    if (!in_range(p.anisotropy_aspect, 0.01, 100.0) ||
        (!anisotropic && p.anisotropy_aspect != 1.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": anisotropy_aspect = %g, expected [0.01, 100] for a conductor "
                            "or a coat, 1 for the other types",
                            p.anisotropy_aspect);
    if (p.anisotropy_aspect != 1.0 && p.tangent_input < 0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": anisotropy_aspect %g needs a tangent_input",
                            p.anisotropy_aspect);
    if (!isfinite(p.anisotropic_rotation))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": anisotropic_rotation = %g, expected finite (turns)",
                            p.anisotropic_rotation);
    int framable = anisotropic || p.type == SUNLIT_MATERIAL_LAMBERT ||
                   p.type == SUNLIT_MATERIAL_DISNEY_DIFFUSE ||
                   p.type == SUNLIT_MATERIAL_SHEEN_3X || p.type == SUNLIT_MATERIAL_DIELECTRIC;
    if (p.node_normal_input >= 0 && !framable)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": node_normal_input on a type that has no lobe of its own "
                            "(thin glass, emission, table, mix, add)");
    if (p.bump_shadowing < 0 || p.bump_shadowing > 2)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": bump_shadowing = %d, expected 0 (none), 1 (Chiang 2019) or 2 "
                            "(Estevez 2019)",
                            p.bump_shadowing);
    if (!p.shader && (p.normal_input >= 0 || p.alpha_input >= 0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": normal_input or alpha_input without a shader to read them");

    sunlit_material *m = sunlit__calloc_array(1, sizeof *m, "material");
    if (!m)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    atomic_init(&m->references, 1);
    sunlit__material *n = &m->node;
    n->bound = 0;
    for (int k = 0; k < SUNLIT__INPUT_FIELDS; ++k) {
        n->input[k] = inputs[k];
        n->bound |= inputs[k] >= 0;
    }
    n->normal_input = n->alpha_input = -1;
    n->kind = (sunlit__material_kind)p.type;
    for (int c = 0; c < 3; ++c) {
        n->rgb[c] = (float)(tinted ? p.tint_rgb[c] : p.color_rgb[c]);
        n->n[c] = (float)p.ior_n[c];
        n->k[c] = (float)p.ior_k[c];
        n->emission[c] = (float)p.emission_rgb[c];
    }
    n->emission_two_sided = p.emission_two_sided;
    n->alpha = rough ? (float)p.roughness : 0.0f;
    n->eta = (float)p.ior;
    n->schlick = p.type == SUNLIT_MATERIAL_CONDUCTOR ? p.fresnel_schlick : 0;
    n->multiscatter = p.type == SUNLIT_MATERIAL_CONDUCTOR && p.multiscatter;
    n->coat_layering = p.type == SUNLIT_MATERIAL_COAT ? p.coat_layering : 0;
    for (int c = 0; c < 3; ++c)
        n->reflection_tint[c] = p.type == SUNLIT_MATERIAL_COAT ? (float)p.reflection_tint_rgb[c]
                                                               : 1.0f;
    if (n->multiscatter)
        sunlit__material_multiscatter_prepare(); /* the table, once, off the render path */
    n->weight = (float)p.mix_weight;
    n->aspect = (float)p.anisotropy_aspect;
    /* Only the fraction of a turn matters; reduced in double so that a
     * large count of turns keeps its fraction in float. */
    n->rotation = (float)(p.anisotropic_rotation - floor(p.anisotropic_rotation));
    m->depth = 1;
    if (p.type == SUNLIT_MATERIAL_COAT || pair) {
        m->child[0] = clone(p.base);
        if (pair)
            m->child[1] = clone(p.second);
        if (!m->child[0] || (pair && !m->child[1])) {
            destroy_tree(m);
            return SUNLIT_ERROR_OUT_OF_MEMORY;
        }
        n->base = &m->child[0]->node;
        n->second = m->child[1] ? &m->child[1]->node : NULL;
        m->depth = 1 + (m->child[1] && m->child[1]->depth > m->child[0]->depth
                            ? m->child[1]->depth
                            : m->child[0]->depth);
    }
    switch (p.type) {
    case SUNLIT_MATERIAL_LAMBERT:
    case SUNLIT_MATERIAL_DISNEY_DIFFUSE:
    case SUNLIT_MATERIAL_CONDUCTOR:
    case SUNLIT_MATERIAL_TABLE:
    case SUNLIT_MATERIAL_COAT:
    case SUNLIT_MATERIAL_EMISSION:
    case SUNLIT_MATERIAL_SHEEN_3X:
    case SUNLIT_MATERIAL_HOLDOUT:
        n->opaque = 1;
        break;
    case SUNLIT_MATERIAL_MIX:
    case SUNLIT_MATERIAL_ADD:
        n->opaque = n->base->opaque && n->second->opaque;
        break;
    default:
        n->opaque = 0;
    }
    if (p.type == SUNLIT_MATERIAL_TABLE) {
        double error = 1.0;
        status = sunlit_brdf_reciprocity_error(p.table, &error);
        if (status != SUNLIT_OK) {
            destroy_tree(m);
            return status;
        }
        /* Retained: the caller may destroy its table handle at once. */
        sunlit_brdf_retain((sunlit_brdf *)p.table);
        n->table = p.table;
        n->table_swap = error < SUNLIT_MATERIAL_TABLE_SWAP_TOLERANCE;
    }
    if (p.type == SUNLIT_MATERIAL_COAT)
        sunlit__material_prepare_coat(n);
    if (n->base)
        n->bound |= n->base->bound;
    if (n->second)
        n->bound |= n->second->bound;
    if (p.type == SUNLIT_MATERIAL_COAT && n->input[SUNLIT__INPUT_ROUGHNESS] >= 0 &&
        !sunlit__material_prepare_coat_grid(n)) {
        destroy_tree(m);
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY, FN ": out of memory (coat grid)");
    }
    if (p.shader && p.normal_input >= 0 && p.bump_shadowing) {
        /* Each diffuse node takes the hit's geometric normal on its per-hit
         * copy, so it and its ancestors are copied per hit. */
        mark_diffuse(m);
        n->bump_shadowing = p.bump_shadowing;
    }
    if (p.shader) {
        status = check_registers(m, p.shader);
        if (status != SUNLIT_OK) {
            destroy_tree(m);
            return status;
        }
        int registers = p.shader->register_count;
        if (p.normal_input >= registers || p.alpha_input >= registers) {
            destroy_tree(m);
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": normal_input %d or alpha_input %d past the shader's %d "
                                "registers",
                                p.normal_input, p.alpha_input, registers);
        }
        sunlit_shader_retain((sunlit_shader *)p.shader);
        n->shader = p.shader;
        n->normal_input = p.normal_input;
        n->alpha_input = p.alpha_input;
    }
    *out = m;
    return SUNLIT_OK;
}

const sunlit__material *sunlit__material_node(const sunlit_material *material)
{
    return material ? &material->node : NULL;
}

static sunlit_status check_direction(const double w[3], const char *name, const char *fn,
                                     float out[3])
{
    if (!w)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn, name);
    double l = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    if (!isfinite(l) || fabs(l - 1.0) > 1e-3)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: %s = (%g, %g, %g) is not a finite unit vector", fn, name, w[0],
                            w[1], w[2]);
    for (int c = 0; c < 3; ++c)
        out[c] = (float)(w[c] / l);
    return SUNLIT_OK;
}

sunlit_status sunlit_material_evaluate(const sunlit_material *material, const double wo[3],
                                       const double wi[3], double value_rgb[3])
{
    const char *fn = "sunlit_material_evaluate";
    if (!material || !value_rgb)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: NULL material or output", fn);
    float o[3], i[3], v[3];
    sunlit_status status;
    if ((status = check_direction(wo, "wo", fn, o)) != SUNLIT_OK ||
        (status = check_direction(wi, "wi", fn, i)) != SUNLIT_OK)
        return status;
    sunlit__material_eval(&material->node, o, i, v);
    for (int c = 0; c < 3; ++c)
        value_rgb[c] = v[c];
    return SUNLIT_OK;
}

sunlit_status sunlit_material_pdf(const sunlit_material *material, const double wo[3],
                                  const double wi[3], double *pdf_w)
{
    const char *fn = "sunlit_material_pdf";
    if (!material || !pdf_w)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: NULL material or output", fn);
    float o[3], i[3];
    sunlit_status status;
    if ((status = check_direction(wo, "wo", fn, o)) != SUNLIT_OK ||
        (status = check_direction(wi, "wi", fn, i)) != SUNLIT_OK)
        return status;
    *pdf_w = sunlit__material_pdf(&material->node, o, i);
    return SUNLIT_OK;
}

sunlit_status sunlit_material_sample_direction(const sunlit_material *material,
                                               const double wo[3], double u1, double u2,
                                               double u3, sunlit_material_sample *out)
{
    const char *fn = "sunlit_material_sample_direction";
    if (!material)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: NULL material", fn);
    float o[3];
    sunlit_status status = check_direction(wo, "wo", fn, o);
    if (status != SUNLIT_OK)
        return status;
    if (!in_range(u1, 0.0, 1.0) || !in_range(u2, 0.0, 1.0) || !in_range(u3, 0.0, 1.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: u1, u2, u3 = %g, %g, %g, expected [0, 1)", fn, u1, u2, u3);
    /* float rounding must not turn a u just below 1 into 1 */
    const float below_one = 0x1.fffffep-1f;
    sunlit__bsdf_sample s;
    sunlit__material_sample(&material->node, o, fminf((float)u1, below_one),
                            fminf((float)u2, below_one), fminf((float)u3, below_one), &s);
    sunlit_material_sample local;
    sunlit_material_sample_init(&local);
    for (int c = 0; c < 3; ++c) {
        local.wi[c] = s.wi[c];
        local.weight[c] = s.weight[c];
    }
    local.pdf_w = s.pdf_w;
    local.flags = s.flags & ~SUNLIT__BSDF_STRAIGHT; /* the library's own flag */
    return sunlit__struct_out(out, &local, sizeof local, sizeof local, "sunlit_material_sample",
                              fn);
}

sunlit_status sunlit_material_emission(const sunlit_material *material, const double wo[3],
                                       double rgb[3])
{
    const char *fn = "sunlit_material_emission";
    if (!material || !rgb)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: NULL material or output", fn);
    float o[3], e[3];
    sunlit_status status = check_direction(wo, "wo", fn, o);
    if (status != SUNLIT_OK)
        return status;
    sunlit__material_emission(&material->node, o, e);
    for (int c = 0; c < 3; ++c)
        rgb[c] = e[c];
    return SUNLIT_OK;
}
