/*
 * material.h — the internal side of the materials (module material): what
 * the tracer calls per hit, in float, without validation (the public
 * sunlit_material_* functions validate once, at create and per call).
 *
 * Frame: the caller gives directions in the local shading frame, normal
 * +z, unit length. wo points towards the camera (the direction the path
 * came from, backward tracing), wi towards the light (the direction the
 * path continues in). Both point away from the surface point.
 *
 * Values: eval returns f_s(wi -> wo) * |cos theta_i| (the BSDF times the
 * cosine of the sampled direction: what a path's throughput is multiplied
 * by, over the pdf), per RGB channel, without the delta components;
 * sample returns the Monte Carlo weight f |cos theta_i| / pdf_w directly.
 * Transmission is in radiance units (the 1/eta^2 of radiance crossing an
 * interface is inside f: Veach 1997, thesis, sec. 5.2).
 *
 * Sides: opaque materials (Lambert, conductor, table, coat over an opaque
 * base) are two-sided: for wo.z < 0 both directions are mirrored through
 * the surface and the material seen from below is the same one. Dielectrics
 * know their side: wo.z > 0 is outside (index 1), wo.z < 0 inside (index
 * ior). Thin glass is symmetric.
 *
 * Thread safety: a prepared material is read-only; every function here is
 * safe to call from any number of threads at once.
 */
#ifndef SUNLIT_MATERIAL_H
#define SUNLIT_MATERIAL_H

#include "../core/core.h"

#include <stddef.h>

/* Sample flags, as in sunlit.h (the public enum has the same values), and
 * one of the library's own: STRAIGHT, with TRANSMISSION | DELTA, marks a
 * direction that goes on unchanged (wi = -wo: a thin sheet's or a
 * Transparent BSDF's straight transmission), which the tracer passes as it
 * passes a cut-out's hole, and which shadow rays pass weighted by
 * sunlit__bsdf_straight_through. The public sample leaves it out. */
enum {
    SUNLIT__BSDF_REFLECTION = 1,
    SUNLIT__BSDF_TRANSMISSION = 2,
    SUNLIT__BSDF_DELTA = 4,
    SUNLIT__BSDF_STRAIGHT = 8
};

/* The kinds of lobe that the light passes and the rays' visibility tell
 * apart, as Cycles' closure classes do (kernel/svm/types.h,
 * CLOSURE_IS_BSDF_DIFFUSE / _GLOSSY / _TRANSMISSION): diffuse (Lambert,
 * Disney diffuse, the 3.x sheen), glossy (every reflection of a conductor,
 * a table, a coat or a dielectric) and transmission (a dielectric's or
 * thin glass's refraction). */
enum {
    SUNLIT__LOBE_DIFFUSE = 0,
    SUNLIT__LOBE_GLOSSY = 1,
    SUNLIT__LOBE_TRANSMISSION = 2,
    SUNLIT__LOBE_KINDS = 3
};

typedef enum sunlit__material_kind {
    SUNLIT__MAT_LAMBERT = 0,
    SUNLIT__MAT_CONDUCTOR,
    SUNLIT__MAT_DIELECTRIC,
    SUNLIT__MAT_THIN_GLASS,
    SUNLIT__MAT_COAT,
    SUNLIT__MAT_MIX,
    SUNLIT__MAT_EMISSION,
    SUNLIT__MAT_TABLE,
    SUNLIT__MAT_DISNEY_DIFFUSE,
    SUNLIT__MAT_ADD,
    SUNLIT__MAT_SHEEN_3X,
    SUNLIT__MAT_HOLDOUT
} sunlit__material_kind;

/* Points of the coat's directional albedo table E_c(cos theta). */
#define SUNLIT__COAT_ALBEDO_POINTS 33

/* A coat whose roughness varies per hit keeps its albedo table at these
 * roughnesses r = k / (SUNLIT__COAT_GRID - 1) (alpha = r^2, the grid even
 * in Blender's perceptual roughness), each row the table and then its
 * coat_base_scale; a hit interpolates linearly in r between rows. */
#define SUNLIT__COAT_GRID 17
#define SUNLIT__COAT_GRID_ROW (SUNLIT__COAT_ALBEDO_POINTS + 1)

/* The fields a shading program can drive per hit (sunlit_material_params'
 * *_input), in this order in sunlit__material.input. */
enum {
    SUNLIT__INPUT_COLOR = 0,
    SUNLIT__INPUT_TINT,
    SUNLIT__INPUT_ROUGHNESS,
    SUNLIT__INPUT_WEIGHT,
    SUNLIT__INPUT_EMISSION,
    SUNLIT__INPUT_TANGENT,     /* the anisotropy's tangent, world */
    SUNLIT__INPUT_NODE_NORMAL, /* the node's own normal, world */
    SUNLIT__INPUT_FIELDS
};

/* The largest scale of an ADD's second lobe (sunlit.h, mix_weight). */
#define SUNLIT__MAX_ADD_SCALE 16.0f

/* At most this many nodes of a material tree read registers (the per-hit
 * copy lives on the tracer's stack). */
#define SUNLIT__MAX_BOUND_NODES 16

typedef struct sunlit__material sunlit__material;
struct sunlit__material {
    sunlit__material_kind kind;
    float rgb[3];      /* Lambert albedo; conductor Schlick F0; glass and coat: the tint */
    float alpha;       /* GGX alpha; 0 = smooth (delta) for dielectric and coat */
    float eta;         /* dielectric, thin glass, coat: index of refraction (> 1) */
    float n[3], k[3];  /* conductor: complex index per channel */
    int schlick;       /* conductor: a sunlit_fresnel_model (0 complex, 1 Schlick, 2 Cycles 3.x) */
    float emission[3]; /* emitted radiance towards the +z side */
    int emission_two_sided; /* the root's: towards -z too (sunlit_material_params) */
    float weight;      /* mix: weight of `second`; add: its scale */
    const sunlit__material *base;   /* coat: the base; mix, add: the first */
    const sunlit__material *second; /* mix, add: the second */
    /* Table: the shared tabular BRDF; swap 1 samples by reciprocity
     * (reciprocity error below the tolerance), 0 by the cosine + swap
     * mixture. */
    const sunlit_brdf *table;
    int table_swap;
    /* Coat: directional albedo of the coat interface alone at
     * cos theta = k / (points - 1), for the base's attenuation 1 - E_c. */
    float coat_albedo[SUNLIT__COAT_ALBEDO_POINTS];
    /* Coat: the base's extra factor, 1 / (1 - E_c,avg) over a Lambert base
     * (the light the coat's underside returns to a diffuse base, material.c),
     * else 1. */
    float coat_base_scale;
    int opaque;        /* 1: two-sided and reflecting only */
    /* Coat: 0 reciprocal albedo scaling, 1 Cycles 4's layering (the view
     * direction only, the tint by the refracted path; material.c); the
     * tint of the coat's own reflection (1 = clear). */
    int coat_layering;
    float reflection_tint[3];
    /* Conductor: 1 adds the light of multiple scattering between
     * microfacets (Turquin 2019 energy compensation; material.c). */
    int multiscatter;
    /* Per-hit inputs: the register each field reads (SUNLIT__INPUT_*), or
     * -1; `bound` is 1 when this node or one below it reads one. */
    int input[SUNLIT__INPUT_FIELDS];
    int bound;
    /* Coat with a per-hit roughness: SUNLIT__COAT_GRID rows (owned). */
    const float *coat_grid;
    /* Diffuse lobes under a bent normal: the shadowing model (sunlit.h,
     * bump_shadowing; 0 none) and the geometric normal in the shading
     * frame, set per hit by the tracer on the per-hit copy. */
    int shadow_model;
    float shadow_ng[3];
    /* The root's program and its normal and coverage registers (-1 none);
     * NULL / -1 below the root. */
    const sunlit_shader *shader;
    int normal_input;
    int alpha_input;
    int bump_shadowing; /* the root's: the model its diffuse copies take */
    /* The node's own frame ("node frames" below). aspect: the GGX lobe's
     * alpha_x = alpha / aspect along the frame's x (the tangent), alpha_y =
     * alpha x aspect; 1 isotropic. rotation: turns of the tangent about the
     * node's normal. Per hit, from the registers: the world tangent and
     * normal, and then `frame` (rows: the node's x, y, z in the shading
     * frame) with framed 1. */
    float aspect;
    float rotation;
    float world_tangent[3];
    float world_normal[3];
    int framed;
    float frame[9];
};

/* The BSDF of a bound material at one hit: the bound nodes copied with
 * their inputs read from the program's registers (clamped to their
 * ranges), the unbound subtrees shared with the material. */
typedef struct sunlit__bsdf_storage {
    sunlit__material nodes[SUNLIT__MAX_BOUND_NODES];
    int used;
} sunlit__bsdf_storage;

/* m itself when nothing in it is bound; else its per-hit copy in
 * `storage`. A root with bump shadowing has its diffuse nodes bound, so
 * that their copies can take the hit's geometric normal
 * (sunlit__material_set_shadowing). */
const sunlit__material *sunlit__material_at(const sunlit__material *m,
                                            const float (*registers)[4],
                                            sunlit__bsdf_storage *storage);

/* Cycles' Filter Glossy (bsdf_blur): m with every GGX lobe's alpha along
 * each axis raised to alpha_min (conductor, glass, coat; a delta lobe
 * turns rough), the nodes changed copied into `storage` after the ones
 * this hit holds there (storage->used of them; set it to 0 first when m
 * is not a per-hit copy), or changed in place when already there. m
 * itself when nothing is smoother, or alpha_min is under the library's
 * smallest rough alpha (1e-3). */
const sunlit__material *sunlit__material_blur(const sunlit__material *m, float alpha_min,
                                              sunlit__bsdf_storage *storage);

/* Give every diffuse node of the per-hit copy the geometric normal in its
 * shading frame (ng_local, unit), for the root's bump shadowing. */
void sunlit__material_set_shadowing(sunlit__bsdf_storage *storage, int model,
                                    const float ng_local[3]);

/* Node frames: a node with its own normal (SUNLIT__INPUT_NODE_NORMAL) or
 * an anisotropic lobe (aspect != 1, with SUNLIT__INPUT_TANGENT) evaluates
 * its lobe in a frame of its own: directions in the shading frame are
 * turned by `frame` before the lobe and sampled directions turned back
 * (a rotation: densities are unchanged). Composites hand their children
 * the shading-frame directions; a coat turns only for its own lobe and
 * the cosines of its layering, its base keeping the shading frame.
 *
 * After sunlit__material_at, the tracer gives every such node of the
 * per-hit copy its frame: the shading frame's axes t, b, n (world, n on
 * the front of the triangle), side (1 when the viewer sees the front, -1
 * the back), mirrored (1 when wo lies below the shading frame, so that
 * opaque nodes mirror their directions), and the geometric normal and the
 * direction to the viewer (world, the viewer's side) against which a
 * node's normal is bent as Cycles' ensure_valid_reflection bends the
 * root's. Call it after sunlit__material_set_shadowing. */
void sunlit__material_set_frames(sunlit__bsdf_storage *storage, const float t[3],
                                 const float b[3], const float n[3], float side, int mirrored,
                                 const float ng_viewer[3], const float incoming[3]);

/* A direction from the shading frame into the node's own (out = frame w)
 * and back (out = frame^T w); the identity for a node without one. out
 * may be w. */
static inline void sunlit__material_to_node(const sunlit__material *m, const float w[3],
                                            float out[3])
{
    if (!m->framed) {
        out[0] = w[0], out[1] = w[1], out[2] = w[2];
        return;
    }
    const float *f = m->frame;
    float x = f[0] * w[0] + f[1] * w[1] + f[2] * w[2];
    float y = f[3] * w[0] + f[4] * w[1] + f[5] * w[2];
    float z = f[6] * w[0] + f[7] * w[1] + f[8] * w[2];
    out[0] = x, out[1] = y, out[2] = z;
}

static inline void sunlit__material_from_node(const sunlit__material *m, const float w[3],
                                              float out[3])
{
    if (!m->framed) {
        out[0] = w[0], out[1] = w[1], out[2] = w[2];
        return;
    }
    const float *f = m->frame;
    float x = f[0] * w[0] + f[3] * w[1] + f[6] * w[2];
    float y = f[1] * w[0] + f[4] * w[1] + f[7] * w[2];
    float z = f[2] * w[0] + f[5] * w[1] + f[8] * w[2];
    out[0] = x, out[1] = y, out[2] = z;
}

/* Fill a coat's roughness grid (at create). Returns 0 when out of memory. */
int sunlit__material_prepare_coat_grid(sunlit__material *m);



typedef struct sunlit__bsdf_sample {
    float wi[3];
    float weight[3]; /* f |cos theta_i| / pdf_w (delta: the lobe's weight) */
    float pdf_w;     /* per steradian; for a delta lobe its discrete probability */
    unsigned flags;  /* SUNLIT__BSDF_*; 0 = no sample (absorbed) */
    /* A transmission through a dielectric: (eta_t / eta_i)^2 of the
     * interface crossed, whose inverse the weight carries (radiance's
     * 1/eta^2); what Russian roulette divides out (pbrt-v4's etaScale). 0
     * or 1 otherwise. */
    float eta_scale;
    /* f |cos theta_i| of the sample (delta: the lobe's mass), so that
     * composites can mix samples: weight = value / pdf_w. */
    float value[3];
    /* The kind of lobe that drew it (SUNLIT__LOBE_*), and for a
     * transmission the GGX alpha of that lobe (0: smooth; Cycles'
     * Transparent Glass threshold reads it). */
    int lobe;
    float roughness;
} sunlit__bsdf_sample;

/* f_s |cos theta_i| (no delta components). */
void sunlit__material_eval(const sunlit__material *m, const float wo[3], const float wi[3],
                           float value[3]);
/* sunlit__material_eval split by kind of lobe: lobes[k] is the part of
 * f_s |cos theta_i| that lobes of kind k (SUNLIT__LOBE_*) give; the kinds
 * sum to sunlit__material_eval's value. For the light passes, at the
 * camera path's first surface only. */
void sunlit__material_eval_lobes(const sunlit__material *m, const float wo[3],
                                 const float wi[3], float lobes[SUNLIT__LOBE_KINDS][3]);
/* Density per steradian with which sample draws wi (no delta components). */
float sunlit__material_pdf(const sunlit__material *m, const float wo[3], const float wi[3]);
/* Draw wi from (u1, u2, u3) in [0, 1)^3; u3 picks the lobe. */
void sunlit__material_sample(const sunlit__material *m, const float wo[3], float u1, float u2,
                             float u3, sunlit__bsdf_sample *out);
/* Emitted radiance towards wo. */
void sunlit__material_emission(const sunlit__material *m, const float wo[3], float rgb[3]);

/* Fresnel reflectance of a dielectric interface (exact, unpolarised; Born &
 * Wolf, "Principles of Optics", 1.5.2): cos_i the cosine on the incident
 * side (>= 0), eta = eta_t / eta_i. 1 beyond total internal reflection;
 * *cos_t receives the cosine of the refracted direction (0 then). */
float sunlit__fresnel_dielectric(float cos_i, float eta, float *cos_t);

/* The white single-scattering GGX lobe's directional albedo E(mu, alpha)
 * (the multiple-scattering compensation's table, made once per process on
 * first use, or now by _prepare). */
float sunlit__ggx_single_albedo(float mu, float alpha);
void sunlit__material_multiscatter_prepare(void);

/* Fill the coat's albedo table (at create). */
void sunlit__material_prepare_coat(sunlit__material *m);

/* A coat's interface albedo E_c at cos theta = |mu|: the exact Fresnel
 * reflectance for a smooth coat, the prepared table (linear) for a rough
 * one. The one definition the material's energy terms and the tracer's
 * denoising albedo share. */
float sunlit__material_coat_albedo(const sunlit__material *m, float mu);

/* The prepared node of a public handle (for the tracer); NULL for NULL. */
const sunlit__material *sunlit__material_node(const sunlit_material *material);


/* ---- what the tracer asks of a BSDF (queries.c) ---- */

/* 1 when the BSDF has a lobe that eval and pdf see (so next-event
 * estimation can reach it); 0 for pure mirrors, smooth glass, thin glass
 * and pure emitters. */
int sunlit__bsdf_has_smooth_lobe(const sunlit__material *m);
/* The weight of the tree's holdout leaves (SUNLIT_MATERIAL_HOLDOUT): a
 * mix's and an add's weights down to them, clamped to [0, 1]; 0 without. */
float sunlit__bsdf_holdout_weight(const sunlit__material *m);
/* The share of light m lets straight through (wi = -wo) per channel, at
 * |cos theta| = mu against its normal: a thin sheet's (1 - 2F / (1 + F))
 * x tint (F the Fresnel reflectance of one interface at mu), weighted as
 * the mix and add shaders weigh their children; 0 elsewhere (a coat's base
 * is opaque). It is the expectation of a sample's weight over the samples
 * flagged SUNLIT__BSDF_STRAIGHT, so that a shadow ray and a BSDF ray agree.
 * Returns 1 when any channel is above 0. */
int sunlit__bsdf_straight_through(const sunlit__material *m, float mu, float rgb[3]);
/* Whether any node of m lets light straight through (a thin sheet under
 * mixes and adds), whatever the angle and the inputs. */
int sunlit__bsdf_has_straight(const sunlit__material *m);
/* 1 for a BSDF that only emits (scatters nothing). */
int sunlit__bsdf_is_emitter_only(const sunlit__material *m);
/* The denoising albedo at cos theta_o = mu: closed forms for the analytic
 * kinds; for a BSDF holding a table, the path's own sample weight (an
 * unbiased one-sample estimate) when it has one. */
void sunlit__bsdf_albedo(const sunlit__material *m, float mu, const sunlit__bsdf_sample *sample,
                         float out[3]);
/* The same albedo split by kind of lobe (the light passes' colours,
 * Cycles' Diffuse / Glossy / Transmission Color): out[k] is what lobes of
 * kind k give of it. A BSDF holding a table gives the path's sample weight
 * to the kind of lobe that drew it. */
void sunlit__bsdf_albedo_lobes(const sunlit__material *m, float mu,
                               const sunlit__bsdf_sample *sample,
                               float out[SUNLIT__LOBE_KINDS][3]);

#endif
