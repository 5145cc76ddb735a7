/*
 * shading.h — the internal side of the shading programs (module shading):
 * what the tracer calls per hit, in float, without validation (programs are
 * checked once, at sunlit_shader_create).
 *
 * Thread safety: a created shader is read-only; running it writes only the
 * caller's registers, so any number of threads may run one at once.
 */
#ifndef SUNLIT_SHADING_H
#define SUNLIT_SHADING_H

#include "../core/core.h"

#include <stddef.h>
#include <stdint.h>
#ifndef __cplusplus
#include <stdatomic.h>
#endif

#ifdef __cplusplus
extern "C" {
#endif

#define SUNLIT__MAX_REGISTERS 1024

#ifndef __cplusplus
/* A created program: the ops (validated), its textures (retained), its
 * attributes by the hash of their names, and its tables. */
struct sunlit_shader {
    atomic_int references;
    sunlit_shader_op *ops;
    int op_count;
    int register_count;
    sunlit_texture **textures;
    int texture_count;
    uint32_t *attribute_hashes;
    int attribute_count;
    float *data;
    int64_t data_count;
    /* What the ops read of the hit beyond its frame and UVs
     * (SUNLIT__NEEDS_*), so that the tracer fills only that. */
    int needs;
    /* sunlit_shader_program.bump_filter_width: the tracer's surface
     * offsets are the footprint times it. */
    float bump_filter_width;
    /* The image ops that read the hit's own UV map (an INPUT UV op,
     * unshifted, writes their coordinates): the tracer asks for their
     * texels as soon as it knows the hit (sunlit__shader_prefetch_uv), so
     * that the first lookup's wait for memory overlaps the shading
     * point's set-up. NULL when there is none. */
    int *uv_images;
    int uv_image_count;
};
#endif

/* The name hash attributes are matched by (FNV-1a, 32 bits; Fowler, Noll,
 * Vo): the mesh's names are hashed at add_mesh, the program's at create,
 * and a hit compares integers. "" hashes to 0: the mesh's default UV map. */
uint32_t sunlit__attribute_hash(const char *name);

/* Where a program reads a mesh attribute at the hit: the scene's callback
 * (scene/attributes.c), or the public evaluate's table. kind: 0 generic, 1
 * the tangent (world frame, w the sign). Returns 0 and zeros when the mesh
 * has no such attribute. */
typedef int (*sunlit__attribute_reader)(const void *context, uint32_t name_hash, int kind,
                                        int shift, float out[4]);
/* The same for the hit's own inputs (sunlit_shader_input) at a shifted
 * point (shift 1 or 2, for Bump's height samples). */
typedef void (*sunlit__input_reader)(const void *context, int which, int shift, float out[4]);

/* Parts of a shading point the scene may leave out when no op reads them. */
enum {
    SUNLIT__NEEDS_OBJECT = 1,  /* object_position, generated */
    SUNLIT__NEEDS_OBJECT_NORMAL = 2,
    SUNLIT__NEEDS_OFFSETS = 4  /* dP (Bump) */
};

/* The hit as a program sees it (world frame, unit directions). normal and
 * geometric_normal face the viewer's side (Cycles' sd->N and sd->Ng);
 * backfacing says the ray hit the face's back. */
typedef struct sunlit__shading_point {
    float position[3];
    float normal[3];
    float geometric_normal[3];
    float incoming[3];
    float uv[2];
    float object_position[3];
    float generated[3];
    float object_normal[3];
    /* The object's normal transform (row-major 3 x 3, the inverse
     * transpose of object_to_world's 3 x 3), for object-space normal maps. */
    float object_normal_to_world[9];
    int backfacing;
    /* Two small offsets along the surface (world), about one pixel's
     * footprint long, at which INPUT and ATTRIBUTE ops with constant[0] 1
     * or 2 read (finite differences for Bump, as Cycles' ray
     * differentials); zero when unknown (Bump then leaves the normal). */
    float dP[2][3];
    sunlit__attribute_reader read_attribute;
    sunlit__input_reader read_shifted_input;
    const void *attribute_context;
} sunlit__shading_point;

/* Run the program: registers[register_count][4] are zeroed, then every op
 * writes its output. */
void sunlit__shader_run(const sunlit_shader *shader, const sunlit__shading_point *point,
                        float (*registers)[4]);

/* The fields of an IMAGE op's mode (sunlit_render.h, SUNLIT_OP_IMAGE):
 * interpolation | extension << 4, and bit 8 for a UDIM tile table. */
static inline int sunlit__image_interpolation(int mode) { return mode & 15; }
static inline int sunlit__image_extension(int mode) { return (mode >> 4) & 15; }
static inline int sunlit__image_is_udim(int mode) { return (mode >> 8) != 0; }

/* A texture's RGBA at Blender (u, v), as sunlit_texture_lookup without
 * checks (texture_oiio.cpp). Never throws; a failed lookup reads
 * (0, 0, 0, 1). */
void sunlit__texture_lookup_f(const sunlit_texture *texture, float u, float v,
                              int interpolation, int extension, float rgba[4]);

/* Start fetching the texels a lookup at (u, v) will read into the CPU's
 * caches (a hint: no result, no effect on any lookup's value; nothing for
 * a texture not yet pinned, a tiled file, or non-finite (u, v)). */
void sunlit__texture_prefetch(const sunlit_texture *texture, float u, float v,
                              int interpolation, int extension);
/* What sunlit__texture_prefetch asks for, for tests: the addresses (at
 * most 8, their count returned) and the pinned pixels' range (NULL and 0
 * for a texture that is not pinned). Pins the texture. */
int sunlit__texture_prefetch_lines(const sunlit_texture *texture, float u, float v,
                                   int interpolation, int extension, const void *lines[8],
                                   const void **pixels, size_t *bytes);

/* Prefetch the texels of the program's UV-driven image ops at the hit's
 * uv (shading.h, uv_images): a hint, no effect on any value. */
void sunlit__shader_prefetch_uv(const sunlit_shader *shader, const float uv[2]);

/* Cycles' ensure_valid_reflection (kernel/closure/bsdf_util.h): the
 * shading normal n bent towards the geometric one ng (both unit, on the
 * side of the viewer direction wo) just enough that wo's mirror reflection
 * about it lies above the surface by a small margin; n itself when it
 * already does. Used for normal and bump maps, where a perturbed normal
 * would otherwise reflect into the surface and render black facets. */
void sunlit__ensure_valid_reflection(const float ng[3], const float wo[3], float n[3]);

#ifdef __cplusplus
}
#endif

#endif
