/*
 * program.c — shading programs: checked once at create (every op's
 * opcode, mode, registers, resource and table range, with the op's index
 * in the message), then run per hit by eval.c without checks.
 */
#include "shading.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

uint32_t sunlit__attribute_hash(const char *name)
{
    /* FNV-1a, 32 bits (offset basis 2166136261, prime 16777619). The empty
     * name is 0 by definition (the default UV map), and a non-empty name
     * that would hash to 0 is moved to 1 to stay distinct from it. */
    if (!name || !*name)
        return 0u;
    uint32_t h = 2166136261u;
    for (const unsigned char *c = (const unsigned char *)name; *c; ++c) {
        h ^= *c;
        h *= 16777619u;
    }
    return h ? h : 1u;
}

void sunlit_shader_op_init(sunlit_shader_op *op)
{
    if (!op)
        return;
    memset(op, 0, sizeof *op);
    op->size = sizeof *op;
    op->opcode = SUNLIT_OP_CONSTANT;
    for (int k = 0; k < 4; ++k)
        op->in[k] = -1;
}

void sunlit_shader_program_init(sunlit_shader_program *program)
{
    if (!program)
        return;
    memset(program, 0, sizeof *program);
    program->size = sizeof *program;
    program->bump_filter_width = 1.0;
}

void sunlit_shading_point_init(sunlit_shading_point *point)
{
    if (!point)
        return;
    memset(point, 0, sizeof *point);
    point->size = sizeof *point;
    point->normal[2] = point->geometric_normal[2] = point->incoming[2] = 1.0;
    point->object_normal[2] = 1.0;
}

static void destroy(sunlit_shader *s)
{
    for (int k = 0; k < s->texture_count; ++k)
        sunlit_texture_release(s->textures[k]);
    free(s->textures);
    free(s->ops);
    free(s->attribute_hashes);
    free(s->data);
    free(s->uv_images);
    free(s);
}

void sunlit_shader_retain(sunlit_shader *shader)
{
    if (shader)
        atomic_fetch_add_explicit(&shader->references, 1, memory_order_relaxed);
}

void sunlit_shader_release(sunlit_shader *shader)
{
    if (shader && atomic_fetch_sub_explicit(&shader->references, 1, memory_order_acq_rel) == 1)
        destroy(shader);
}

void sunlit_shader_destroy(sunlit_shader *shader)
{
    sunlit_shader_release(shader);
}

#define FN "sunlit_shader_create"

/* The largest `mode` each opcode takes (its variants), or -1 when the mode
 * is a bit field checked by check_op itself. */
static int max_mode(int opcode)
{
    switch (opcode) {
    case SUNLIT_OP_INPUT:
        return SUNLIT_INPUT_COUNT - 1;
    case SUNLIT_OP_ATTRIBUTE:
        return 1;
    case SUNLIT_OP_MATH:
        return SUNLIT_MATH_OPERATION_COUNT - 1;
    case SUNLIT_OP_VECTOR_MATH:
        return SUNLIT_VMATH_OPERATION_COUNT - 1;
    case SUNLIT_OP_MIX_COLOR:
        return SUNLIT_BLEND_MODE_COUNT - 1;
    case SUNLIT_OP_COLOR_MODEL:
    case SUNLIT_OP_MAP_RANGE:
    case SUNLIT_OP_MAPPING:
        return 3;
    case SUNLIT_OP_CLAMP:
    case SUNLIT_OP_COLOR_RAMP:
    case SUNLIT_OP_BUMP:
        return 1;
    case SUNLIT_OP_NORMAL_MAP:
        return 4;
    case SUNLIT_OP_TANGENT:
        return 3;
    case SUNLIT_OP_GRADIENT:
        return 6;
    case SUNLIT_OP_NOISE:
        return 1;
    case SUNLIT_OP_MUSGRAVE:
        return 4;
    case SUNLIT_OP_IMAGE:
    case SUNLIT_OP_SWIZZLE:
    case SUNLIT_OP_VORONOI:
    case SUNLIT_OP_WAVE:
        return -1;
    default:
        return 0;
    }
}

/* The rows of `data` an op reads: (first, count) floats, or count 0. */
static sunlit_status op_table(const sunlit_shader_op *op, int index, int64_t data_count)
{
    int64_t first = op->resource, count = 0;
    switch (op->opcode) {
    case SUNLIT_OP_COLOR_RAMP:
    case SUNLIT_OP_CURVES: {
        float samples = op->constant[0];
        if (!(samples >= 2.0f && samples <= 4096.0f) || samples != floorf(samples))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": op %d: constant[0] = %g samples, expected an integer in "
                                "2 .. 4096",
                                index, (double)samples);
        count = 4 * (int64_t)samples;
        if (op->opcode == SUNLIT_OP_CURVES &&
            !(isfinite(op->constant[1]) && isfinite(op->constant[2]) &&
              op->constant[2] > op->constant[1]))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": op %d: the curve's range [%g, %g] is empty or not finite",
                                index, (double)op->constant[1], (double)op->constant[2]);
        break;
    }
    case SUNLIT_OP_BRICK:
        count = 6;
        break;
    default:
        return SUNLIT_OK;
    }
    if (first < 0 || first + count > data_count)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": op %d reads data[%lld .. %lld), past the %lld given", index,
                            (long long)first, (long long)(first + count),
                            (long long)data_count);
    return SUNLIT_OK;
}

static sunlit_status check_op(const sunlit_shader_program *p, const sunlit_shader_op *op,
                              int index)
{
    if (op->opcode < 0 || op->opcode >= SUNLIT_OP_COUNT)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, FN ": op %d: unknown opcode %d",
                            index, op->opcode);
    if (op->out < 0 || op->out >= p->register_count)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": op %d writes register %d, past the %d registers", index,
                            op->out, p->register_count);
    for (int k = 0; k < 4; ++k)
        if (op->in[k] < -1 || op->in[k] >= p->register_count)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": op %d reads register %d (in[%d]), past the %d registers",
                                index, op->in[k], k, p->register_count);
    for (int k = 0; k < 4; ++k)
        if (!isfinite(op->constant[k]))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": op %d: constant[%d] is not finite", index, k);
    if ((op->opcode == SUNLIT_OP_INPUT || op->opcode == SUNLIT_OP_ATTRIBUTE) &&
        !(op->constant[0] == 0.0f || op->constant[0] == 1.0f || op->constant[0] == 2.0f))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": op %d: constant[0] = %g, expected the shift 0, 1 or 2", index,
                            (double)op->constant[0]);
    int top = max_mode(op->opcode);
    if (top >= 0 && (op->mode < 0 || op->mode > top))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": op %d (opcode %d): mode %d, expected 0 .. %d", index,
                            op->opcode, op->mode, top);
    switch (op->opcode) {
    case SUNLIT_OP_IMAGE:
        if (sunlit__image_interpolation(op->mode) > SUNLIT_INTERPOLATION_SMART ||
            sunlit__image_extension(op->mode) > SUNLIT_EXTENSION_MIRROR || (op->mode >> 8) < 0 ||
            (op->mode >> 8) > 1)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": op %d: mode %#x is not interpolation | extension << 4 | "
                                "udim << 8",
                                index, (unsigned)op->mode);
        if (sunlit__image_is_udim(op->mode)) {
            int64_t at = op->resource;
            if (at < 0 || at >= p->data_count)
                return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                    FN ": op %d: its UDIM table at data[%lld] is past the data",
                                    index, (long long)at);
            float n = p->data[at];
            if (!(n >= 1.0f && n <= 1000.0f) || n != floorf(n) || at + 1 + 2 * (int64_t)n >
                                                                     p->data_count)
                return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                    FN ": op %d: UDIM table of %g tiles does not fit the data",
                                    index, (double)n);
            for (int64_t k = 0; k < (int64_t)n; ++k) {
                float tile = p->data[at + 1 + 2 * k], texture = p->data[at + 2 + 2 * k];
                if (!(tile >= 1001.0f && tile <= 1100.0f) || tile != floorf(tile) ||
                    !(texture >= 0.0f && texture < (float)p->texture_count) ||
                    texture != floorf(texture))
                    return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                        FN ": op %d: UDIM entry %lld: tile %g, texture %g (of "
                                        "%d): expected a tile 1001 .. 1100 and a texture index",
                                        index, (long long)k, (double)tile, (double)texture,
                                        p->texture_count);
            }
        } else if (op->resource < 0 || op->resource >= p->texture_count) {
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": op %d reads texture %d of %d", index, op->resource,
                                p->texture_count);
        }
        break;
    case SUNLIT_OP_ATTRIBUTE:
        if (op->resource < 0 || op->resource >= p->attribute_count)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": op %d reads attribute %d of %d", index, op->resource,
                                p->attribute_count);
        break;
    case SUNLIT_OP_NORMAL_MAP:
        if (op->mode == 0 && (op->resource < 0 || op->resource >= p->attribute_count))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": op %d (tangent-space normal map) reads the tangent of "
                                "attribute %d of %d",
                                index, op->resource, p->attribute_count);
        break;
    case SUNLIT_OP_SWIZZLE:
        if (op->mode < 0 || op->mode > 0xFF)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": op %d: swizzle mode %#x, expected 4 components of 2 bits",
                                index, (unsigned)op->mode);
        break;
    case SUNLIT_OP_VORONOI:
        if ((op->mode & 15) > 3 || ((op->mode >> 4) & 15) > 1 || (op->mode >> 8) < 0 ||
            (op->mode >> 8) > 1)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": op %d: Voronoi mode %#x is not metric | output << 4 | "
                                "hash << 8",
                                index, (unsigned)op->mode);
        break;
    case SUNLIT_OP_WAVE:
        if ((op->mode & 15) > 1 || ((op->mode >> 4) & 15) > 3 || (op->mode >> 8) < 0 ||
            (op->mode >> 8) > 2)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": op %d: Wave mode %#x is not type | direction << 4 | "
                                "profile << 8",
                                index, (unsigned)op->mode);
        break;
    default:
        break;
    }
    return op_table(op, index, p->data_count);
}

/* What an op needs of the shading point beyond its frame and UVs
 * (SUNLIT__NEEDS_*). */
static int op_needs(const sunlit_shader_op *op)
{
    int needs = 0;
    if ((op->opcode == SUNLIT_OP_INPUT || op->opcode == SUNLIT_OP_ATTRIBUTE) &&
        op->constant[0] != 0.0f)
        needs |= SUNLIT__NEEDS_OFFSETS;
    if (op->opcode == SUNLIT_OP_INPUT &&
        (op->mode == SUNLIT_INPUT_OBJECT || op->mode == SUNLIT_INPUT_GENERATED))
        needs |= SUNLIT__NEEDS_OBJECT;
    if ((op->opcode == SUNLIT_OP_INPUT && op->mode == SUNLIT_INPUT_OBJECT_NORMAL) ||
        (op->opcode == SUNLIT_OP_NORMAL_MAP && (op->mode == 1 || op->mode == 3)))
        needs |= SUNLIT__NEEDS_OBJECT_NORMAL;
    return needs;
}

/* The image ops whose coordinates are the hit's UV map unshifted
 * (shading.h, uv_images): single images (UDIM tiles are chosen by the
 * coordinates), whose coordinate register was last written, before them,
 * by an INPUT op of the UV with no shift. Returns 0 when out of memory. */
static int find_uv_images(sunlit_shader *s)
{
    for (int j = 0; j < s->op_count; ++j) {
        const sunlit_shader_op *op = &s->ops[j];
        if (op->opcode != SUNLIT_OP_IMAGE || sunlit__image_is_udim(op->mode) || op->in[0] < 0)
            continue;
        int writer = j - 1;
        while (writer >= 0 && s->ops[writer].out != op->in[0])
            --writer;
        if (writer < 0)
            continue;
        const sunlit_shader_op *w = &s->ops[writer];
        if (w->opcode != SUNLIT_OP_INPUT || w->mode != SUNLIT_INPUT_UV || w->constant[0] != 0.0f)
            continue;
        if (!s->uv_images) {
            s->uv_images = sunlit__calloc_array((size_t)s->op_count, sizeof(int),
                                                "shader image list");
            if (!s->uv_images)
                return 0;
        }
        s->uv_images[s->uv_image_count++] = j;
    }
    return 1;
}

sunlit_status sunlit_shader_create(const sunlit_shader_program *program, sunlit_shader **out)
{
    if (!out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, FN ": NULL output");
    *out = NULL;
    sunlit_shader_program p;
    sunlit_shader_program_init(&p);
    sunlit_status status = sunlit__struct_in(&p, sizeof p, program,
                                             SUNLIT__MIN_SIZE(sunlit_shader_program),
                                             "sunlit_shader_program", FN);
    if (status != SUNLIT_OK)
        return status;
    if (!p.ops || p.op_count < 1 || p.op_count > 65536)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": %d ops%s, expected 1 .. 65536", p.op_count,
                            p.ops ? "" : " (NULL)");
    if (p.register_count < 1 || p.register_count > SUNLIT__MAX_REGISTERS)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": %d registers, expected 1 .. %d", p.register_count,
                            SUNLIT__MAX_REGISTERS);
    if (p.texture_count < 0 || (p.texture_count > 0 && !p.textures) || p.attribute_count < 0 ||
        (p.attribute_count > 0 && !p.attribute_names) || p.data_count < 0 ||
        (p.data_count > 0 && !p.data))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": a count without its array (textures %d, attributes %d, "
                            "data %lld)",
                            p.texture_count, p.attribute_count, (long long)p.data_count);
    if (!(p.bump_filter_width > 0.0 && p.bump_filter_width <= 1.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            FN ": bump_filter_width = %g, expected (0, 1]", p.bump_filter_width);
    for (int k = 0; k < p.texture_count; ++k)
        if (!p.textures[k])
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, FN ": textures[%d] is NULL", k);
    for (int k = 0; k < p.attribute_count; ++k)
        if (!p.attribute_names[k])
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": attribute_names[%d] is NULL", k);
    for (int64_t k = 0; k < p.data_count; ++k)
        if (!isfinite(p.data[k]))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                FN ": data[%lld] is not finite", (long long)k);
    sunlit_shader *s = sunlit__calloc_array(1, sizeof *s, "shader");
    if (!s)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    atomic_init(&s->references, 1);
    s->op_count = p.op_count;
    s->register_count = p.register_count;
    s->ops = sunlit__calloc_array((size_t)p.op_count, sizeof *s->ops, "shader ops");
    if (p.texture_count)
        s->textures = sunlit__calloc_array((size_t)p.texture_count, sizeof *s->textures,
                                           "shader textures");
    if (p.attribute_count)
        s->attribute_hashes = sunlit__calloc_array((size_t)p.attribute_count,
                                                   sizeof *s->attribute_hashes,
                                                   "shader attributes");
    if (p.data_count)
        s->data = sunlit__calloc_array((size_t)p.data_count, sizeof *s->data, "shader data");
    if (!s->ops || (p.texture_count && !s->textures) ||
        (p.attribute_count && !s->attribute_hashes) || (p.data_count && !s->data)) {
        destroy(s);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    /* The caller's ops at its stride (ops[0].size), each checked. */
    for (int k = 0; k < p.op_count; ++k)
        sunlit_shader_op_init(&s->ops[k]);
    status = SUNLIT__STRUCT_IN_ARRAY(sunlit_shader_op, s->ops, p.op_count, p.ops, FN);
    for (int k = 0; status == SUNLIT_OK && k < p.op_count; ++k)
        status = check_op(&p, &s->ops[k], k);
    if (status != SUNLIT_OK) {
        destroy(s);
        return status;
    }

    for (int k = 0; k < p.texture_count; ++k) {
        sunlit_texture_retain(p.textures[k]);
        s->textures[s->texture_count++] = p.textures[k];
    }
    s->attribute_count = p.attribute_count;
    for (int k = 0; k < p.attribute_count; ++k)
        s->attribute_hashes[k] = sunlit__attribute_hash(p.attribute_names[k]);
    if (p.data_count)
        memcpy(s->data, p.data, (size_t)p.data_count * sizeof *s->data);
    s->data_count = p.data_count;
    for (int k = 0; k < p.op_count; ++k)
        s->needs |= op_needs(&s->ops[k]);
    s->bump_filter_width = (float)p.bump_filter_width;
    if (!find_uv_images(s)) {
        destroy(s);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    *out = s;
    return SUNLIT_OK;
}

#undef FN

/* ---- running a program outside a render ------------------------------------ */

typedef struct table_attributes {
    const sunlit_shader *shader;
    const double *values, *tangents;
} table_attributes;

static int read_table(const void *context, uint32_t name_hash, int kind, int shift,
                      float out[4])
{
    const table_attributes *t = context;
    (void)shift; /* a table has one point: its offsets read the same */
    const double *source = kind ? t->tangents : t->values;
    out[0] = out[1] = out[2] = out[3] = 0.0f;
    if (!source)
        return 0;
    for (int k = 0; k < t->shader->attribute_count; ++k)
        if (t->shader->attribute_hashes[k] == name_hash) {
            for (int c = 0; c < 4; ++c)
                out[c] = (float)source[4 * k + c];
            return 1;
        }
    return 0;
}

static void to_float3(float out[3], const double in[3])
{
    for (int k = 0; k < 3; ++k)
        out[k] = (float)in[k];
}

sunlit_status sunlit_shader_evaluate(const sunlit_shader *shader,
                                     const sunlit_shading_point *point, double *registers,
                                     int register_count)
{
    static const char *fn = "sunlit_shader_evaluate";
    if (!shader || !point || !registers)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: NULL argument", fn);
    if (register_count != shader->register_count)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: room for %d registers, the program has %d", fn,
                            register_count, shader->register_count);
    sunlit_shading_point q;
    sunlit_shading_point_init(&q);
    sunlit_status status = sunlit__struct_in(&q, sizeof q, point, sizeof q,
                                             "sunlit_shading_point", fn);
    if (status != SUNLIT_OK)
        return status;
    sunlit__shading_point sp;
    memset(&sp, 0, sizeof sp);
    to_float3(sp.position, q.position);
    to_float3(sp.normal, q.normal);
    to_float3(sp.geometric_normal, q.geometric_normal);
    to_float3(sp.incoming, q.incoming);
    sp.uv[0] = (float)q.uv[0];
    sp.uv[1] = (float)q.uv[1];
    to_float3(sp.object_position, q.object_position);
    to_float3(sp.generated, q.generated);
    to_float3(sp.object_normal, q.object_normal);
    sp.backfacing = q.backfacing != 0;
    sp.object_normal_to_world[0] = sp.object_normal_to_world[4] =
        sp.object_normal_to_world[8] = 1.0f;
    table_attributes table = {shader, q.attributes, q.tangents};
    sp.read_attribute = read_table;
    sp.attribute_context = &table;
    float(*regs)[4] = sunlit__calloc_array((size_t)shader->register_count, sizeof *regs,
                                           "shader registers");
    if (!regs)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    sunlit__shader_run(shader, &sp, regs);
    for (int r = 0; r < shader->register_count; ++r)
        for (int c = 0; c < 4; ++c)
            registers[4 * r + c] = regs[r][c];
    free(regs);
    return SUNLIT_OK;
}
