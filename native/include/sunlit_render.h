/*
 * sunlit_render.h — rendering (modules material, environment, shading,
 * scene and render): materials for backward path tracing, the environment
 * (the panorama and its parallel lights), textures and the shading programs
 * Blender's node graphs compile to, scenes of meshes, instances, materials
 * and lamps on a device's Embree device, and progressive renders of a scene
 * through a camera.
 *
 * Ownership: materials, environments, textures and shading programs are
 * reference counted (sunlit_core.h): a scene retains its materials and its
 * environment, a material its BRDF table and its program, a program its
 * textures; mesh arrays are copied. Scenes and renders are not counted: a
 * scene is destroyed after its renders, a device after its scenes.
 *
 * Units: world Z up, metres where Blender uses them; radiance and
 * irradiance in the panorama's units; material values f_s |cos theta_i| in
 * 1/sr; angles in degrees unless a name ends in _rad.
 */
#ifndef SUNLIT_RENDER_H
#define SUNLIT_RENDER_H

#include "sunlit_detect.h"
#include "sunlit_brdf.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- materials for backward path tracing (module material) --------------- */

/* A material: the BSDF a path tracer evaluates and samples at a hit, plus
 * the radiance it emits. Pure math: no I/O, no Embree.
 *
 * Frame: directions are unit vectors in the local shading frame, the
 * normal +z, given by the caller. wo points towards the camera (where the
 * path came from: backward tracing), wi towards the light (where it goes
 * next); both point away from the surface.
 *
 * Values: evaluate gives f_s(wi -> wo) |cos theta_i| per RGB channel, in
 * 1/sr times the cosine (f_s = f_r for reflection), without the delta
 * (mirror, smooth-glass) components, which only sampling reaches. Radiance
 * transported through a dielectric includes the 1/eta^2 of radiance
 * crossing an interface (Veach 1997, thesis, sec. 5.2). A tabular BRDF
 * (which stores pi f_r, the paper's convention) is converted to f_r at this
 * boundary, once.
 *
 * Sides: Lambert, conductor, table and coat are opaque and two-sided (for
 * wo.z < 0 the surface is seen from below and behaves the same way).
 * Dielectric: wo.z > 0 is outside (index 1), wo.z < 0 inside (index ior).
 * Thin glass is symmetric. Emission leaves the +z side only.
 *
 * Formulas and their sources: docs/rendering.md, "Materials". */
typedef struct sunlit_material sunlit_material;
/* A shading program (module shading, below): what drives a material's
 * inputs per hit. */
typedef struct sunlit_shader sunlit_shader;

typedef enum sunlit_material_type {
    /* f = color / pi (Lambert 1760); cosine-weighted sampling. */
    SUNLIT_MATERIAL_LAMBERT = 0,
    /* GGX microfacet conductor (Walter et al. 2007) with height-correlated
     * Smith masking (Heitz 2014) and visible-normal sampling (Heitz 2018);
     * Fresnel from the complex index ior_n + i ior_k, or Schlick's from
     * color as F0 when fresnel_schlick is set. roughness 0 = a mirror. */
    SUNLIT_MATERIAL_CONDUCTOR = 1,
    /* Dielectric interface of index ior, reflection and transmission:
     * roughness 0 = smooth (Fresnel-weighted delta mirror and refraction),
     * else rough (Walter et al. 2007, eq. 20, 21); tint_rgb tints the
     * transmitted light. */
    SUNLIT_MATERIAL_DIELECTRIC = 2,
    /* A thin sheet of glass of index ior: both interfaces and the internal
     * bounces summed, R = 2F / (1 + F), T = 1 - R (times tint), straight
     * through without offset (windows). Shadow rays pass it by T x tint
     * at their angle, and a path through it scatters nothing there
     * (docs/rendering.md, "Light through thin sheets"). */
    SUNLIT_MATERIAL_THIN_GLASS = 3,
    /* A dielectric coat of index ior and GGX roughness (0 = smooth) over
     * the opaque material `base`, which it attenuates by
     * (1 - E_c(wo)) (1 - E_c(wi)) tint, E_c the coat's directional albedo
     * (albedo scaling, Kulla & Conty 2017): energy-conserving. Over a
     * LAMBERT base also divided by 1 - E_avg, the coat's hemispherical
     * albedo (Kelemen & Szirmay-Kalos 2001): the light the coat returns to
     * the base, so that a base of albedo rho reflects E_c + (1 - E_c) rho in
     * all (white: exactly 1, as Cycles 4's Principled dielectric layer). */
    SUNLIT_MATERIAL_COAT = 4,
    /* (1 - mix_weight) base + mix_weight second. */
    SUNLIT_MATERIAL_MIX = 5,
    /* Black: emits emission_rgb and scatters nothing (lamps). */
    SUNLIT_MATERIAL_EMISSION = 6,
    /* The tabular BRDF `table` (shared, read-only; the material retains
     * it, so the caller may destroy its handle after create). Sampled through reciprocity (the table draws the outgoing
     * direction for a given incident one) when its
     * sunlit_brdf_reciprocity_error is below
     * SUNLIT_MATERIAL_TABLE_SWAP_TOLERANCE, else by an equal mixture of
     * cosine-weighted sampling and that swapped sampler (one-sample MIS,
     * balance heuristic). */
    SUNLIT_MATERIAL_TABLE = 7,
    /* Cycles 3.x Principled's diffuse (Burley 2012, "Physically-based
     * shading at Disney", with Cycles' retro-reflection term,
     * kernel/closure/bsdf_principled_diffuse.h): color_rgb, and roughness
     * the GGX alpha of the Principled's Roughness r (alpha = r^2; the
     * term uses r). Cosine-weighted sampling. */
    SUNLIT_MATERIAL_DISNEY_DIFFUSE = 8,
    /* base + mix_weight x second: Blender's Add Shader, and the lobes of
     * Cycles 3.x's Principled, which are added, not layered (so not
     * energy-conserving, as there). Sampled by each side's albedo. */
    SUNLIT_MATERIAL_ADD = 9,
    /* Cycles 3.x Principled's sheen (kernel/closure/bsdf_principled_sheen.h,
     * after Burley 2012, sec. 5.2: a grazing retro-reflection for cloth):
     * f = color_rgb (1 - wi.h)^5, h the half vector, with no 1/pi (as
     * Burley's and Cycles' sheen term, outside the diffuse's). Meant to be
     * added to a DISNEY_DIFFUSE (ADD, its weight the sheen); cosine-weighted
     * sampling. Appended in 0.3. */
    SUNLIT_MATERIAL_SHEEN_3X = 10,
    /* Blender's Holdout shader: black, scattering nothing, casting its
     * shadow; where the camera sees it (directly or through cut-out holes)
     * its weight in the tree (the mixes' and adds' weights down to it,
     * clamped to 1) is taken out of the pixel's alpha, as Cycles' holdout
     * closure makes the film transparent by its weight
     * (sunlit_scene_set_instance_holdout holds out a whole instance).
     * Appended in 0.3. */
    SUNLIT_MATERIAL_HOLDOUT = 11
} sunlit_material_type;

/* CONDUCTOR's Fresnel (the fresnel_schlick field). */
typedef enum sunlit_fresnel_model {
    SUNLIT_FRESNEL_COMPLEX = 0,       /* exact, from ior_n + i ior_k */
    SUNLIT_FRESNEL_SCHLICK = 1,       /* Schlick's, F0 = color_rgb */
    /* Cycles 3.x Principled's specular: the dielectric Fresnel of index
     * `ior`, normalised to [0, 1], blending color_rgb (its cspec0) to
     * white (kernel/closure/bsdf_util.h, interpolate_fresnel_color). */
    SUNLIT_FRESNEL_PRINCIPLED_3X = 2
} sunlit_fresnel_model;

#define SUNLIT_MATERIAL_TABLE_SWAP_TOLERANCE 0.05

typedef struct sunlit_material_params {
    size_t size; /* set by sunlit_material_params_init */
    sunlit_material_type type;
    /* LAMBERT, DISNEY_DIFFUSE: albedo; CONDUCTOR with fresnel_schlick:
     * F0 (cspec0). [0, 1]. */
    double color_rgb[3];
    /* DIELECTRIC, THIN_GLASS: transmission tint; COAT: the coat's tint of
     * the base (absorption in the coat). [0, 1]. */
    double tint_rgb[3];
    double roughness;    /* GGX alpha: 0 (smooth) or [0.001, 1] */
    double ior;          /* DIELECTRIC, THIN_GLASS, COAT: (1, 4] */
    double ior_n[3];     /* CONDUCTOR: complex index, real part, [0, 100] */
    double ior_k[3];     /* CONDUCTOR: imaginary part (extinction), [0, 100] */
    /* CONDUCTOR: the Fresnel term (SCHLICK from color_rgb, COMPLEX from
     * ior_n and ior_k, PRINCIPLED_3X); the name is that of its first two
     * values, when it was a flag. */
    sunlit_fresnel_model fresnel_schlick;
    /* COAT: the base (opaque); MIX, ADD: the first. Copied at create:
     * the caller may destroy them afterwards. */
    const sunlit_material *base;
    const sunlit_material *second; /* MIX, ADD */
    /* MIX: weight of second, [0, 1]; ADD: its scale, [0, 16] (a tinted
     * sheen's colour can pass 1). */
    double mix_weight;
    const sunlit_brdf *table;      /* TABLE: prepared; retained, not copied */
    double emission_rgb[3];        /* emitted radiance (any type), >= 0 */
    /* Inputs that vary over the surface (appended in 0.3; module shading):
     * the register of the tree's program (the root's `shader`) each field
     * reads per hit, or -1 for the constant above. Values are clamped at
     * the hit to the ranges above (colours and weights to [0, 1], an alpha
     * below 0.001 is smooth). A material with inputs but no program above
     * it renders its constants. */
    int color_input;      /* color_rgb, from .rgb */
    int tint_input;       /* tint_rgb, from .rgb */
    int roughness_input;  /* roughness (GGX alpha), from .x */
    int mix_weight_input; /* mix_weight, from .x (clamped to its type's range) */
    int emission_input;   /* emission_rgb, from .rgb (the root's) */
    /* The root's program (retained), which every node's inputs read. */
    const sunlit_shader *shader;
    /* The root's: the shading normal (world frame, e.g. a NORMAL_MAP op's
     * output; bent where it would reflect below the surface), and the
     * coverage .x in [0, 1] (1 opaque, 0 a hole: cut-outs and blended
     * glass; shadow rays pass it by 1 - coverage). -1: none. */
    int normal_input;
    int alpha_input;
    /* CONDUCTOR: 1 adds the light that scatters between microfacets more
     * than once (Cycles' Multiscatter GGX; energy compensation after
     * Turquin 2019, so a white rough metal reflects all the light at every
     * roughness), 0 single scattering only (Cycles' GGX). Appended in 0.3. */
    int multiscatter;
    /* COAT: how the coat passes light to its base. 0: reciprocal albedo
     * scaling, (1 - E_c(wo)) (1 - E_c(wi)) tint (above). 1: Cycles 4's
     * Principled layering (closure_layering_weight): the base keeps
     * 1 - max(reflection_tint) E_c(wo), the view direction's only (exact
     * energy balance at every angle; not reciprocal, as Cycles), and the
     * tint is Beer's law over the refracted path, tint^(1 / cos theta_t).
     * Appended in 0.3. */
    int coat_layering;
    /* COAT: the colour of the coat's own reflection (Principled v2's
     * Specular Tint), [0, 1]; default 1 (clear). Appended in 0.3. */
    double reflection_tint_rgb[3];
    /* The root's, with a normal_input: how diffuse lobes (LAMBERT,
     * DISNEY_DIFFUSE) under a bent normal are shadowed by the true surface,
     * as Cycles does against the bump terminator. 0 none; 1 Chiang,
     * Kutz, Burley 2019 ("Taming the Shadow Terminator", Cycles 2.90 to
     * 3.x's bump_shadowing_term); 2 Estevez, Kulla, Ortiz 2019 ("A
     * Microfacet-Based Shadowing Function to Solve the Bump Terminator
     * Problem", Cycles 4's, against the unperturbed shading normal).
     * Appended in 0.3. */
    int bump_shadowing;
    /* A node's own frame (appended in 0.3). CONDUCTOR, COAT (its own
     * reflection lobe): anisotropic GGX, the alpha along the tangent
     * roughness / anisotropy_aspect and across it roughness x
     * anisotropy_aspect (1 isotropic; Cycles' Principled: aspect
     * sqrt(1 - 0.9 anisotropic); its Glossy/Anisotropic BSDF: 1 / (1 - a)
     * for a >= 0, 1 + a below), in [0.01, 100]. The tangent is the
     * register tangent_input (world frame; a TANGENT op's output: Cycles'
     * Tangent node or Geometry > Tangent), which an aspect other than 1
     * needs, projected onto the plane of the node's normal and turned
     * about it by anisotropic_rotation (turns: 1 = 360 degrees; Blender's
     * Anisotropic Rotation, finite). Directional albedo tables (coat,
     * multiple scattering) take the mean alpha roughness, as Cycles'.
     * Outside a render (sunlit_material_evaluate and friends), where no
     * hit gives a tangent or a normal, the lobe is isotropic and in the
     * shading frame. */
    int tangent_input;
    double anisotropy_aspect;
    double anisotropic_rotation;
    /* LAMBERT, DISNEY_DIFFUSE, CONDUCTOR, DIELECTRIC, COAT (its own lobe
     * and the cosines of its layering): the node's own normal, the
     * register node_normal_input (world frame, facing the viewer, bent as
     * the root's normal_input is), in place of the shading normal: a BSDF's
     * Normal input inside a mix, Principled's Coat Normal (Cycles gives
     * the coat the interpolated normal when the input is unlinked, not
     * the base's normal map). -1: the shading normal. Needs a shader. */
    int node_normal_input;
    /* The root's: 1 emits emission_rgb from both sides of the surface
     * (Cycles' Emission shader, which lights what lies behind a card as
     * what lies in front), 0 (default) from the front side only, the side
     * the triangle's winding faces. Appended in 0.3. */
    int emission_two_sided;
} sunlit_material_params;

/* Defaults: LAMBERT, color 0.8 grey, tint 1 (clear), roughness 0.2, ior 1.5, the complex
 * index of aluminium (SUNLIT_METAL_ALUMINIUM), complex Fresnel, no
 * children, mix_weight 0.5, no table, no emission, every *_input -1, no
 * shader, anisotropy_aspect 1, anisotropic_rotation 0. */
SUNLIT_API void sunlit_material_params_init(sunlit_material_params *params);

/* Complex indices of refraction (R, G, B) for conductor presets; n then k.
 * Sources: Rakic 1995 (aluminium) and Johnson & Christy 1972 (gold, silver,
 * copper) at about 650, 550, 450 nm as tabulated by refractiveindex.info;
 * chromium from Palik's handbook (1985) spectral data reduced to RGB (as in
 * the Tungsten renderer's table); all rounded to 2 decimals. */
typedef enum sunlit_metal {
    SUNLIT_METAL_ALUMINIUM = 0,
    SUNLIT_METAL_CHROMIUM = 1,
    SUNLIT_METAL_GOLD = 2,
    SUNLIT_METAL_SILVER = 3,
    SUNLIT_METAL_COPPER = 4
} sunlit_metal;
/* Fill n[3], k[3] for a preset; SUNLIT_ERROR_INVALID_ARGUMENT for an
 * unknown one or NULL. Thread-safe. */
SUNLIT_API sunlit_status sunlit_metal_ior(sunlit_metal metal, double n[3], double k[3]);

/* A new material (caller destroys). Validates every field it uses, with a
 * message naming it; children are deep-copied (at most 8 levels). */
SUNLIT_API sunlit_status sunlit_material_create(const sunlit_material_params *params,
                                                sunlit_material **out);
SUNLIT_API void sunlit_material_destroy(sunlit_material *material);
/* Reference counting (a scene retains its materials; a TABLE material
 * retains its table, so the table's handle may be destroyed after create).
 * _destroy releases the creator's reference. Thread-safe. */
SUNLIT_API void sunlit_material_retain(sunlit_material *material);
SUNLIT_API void sunlit_material_release(sunlit_material *material);

/* Flags of a sample. */
typedef enum sunlit_material_flags {
    SUNLIT_MATERIAL_REFLECTION = 1,
    SUNLIT_MATERIAL_TRANSMISSION = 2,
    SUNLIT_MATERIAL_DELTA = 4 /* a mirror or smooth-glass lobe: pdf_w is a probability */
} sunlit_material_flags;

typedef struct sunlit_material_sample {
    size_t size;       /* set by sunlit_material_sample_init */
    double wi[3];      /* unit, towards the light */
    double weight[3];  /* f |cos theta_i| / pdf_w: multiply the throughput by it */
    /* Per steradian; for a delta lobe its discrete probability. 0 with
     * flags 0 when no direction was produced (absorbed, or a microfacet
     * sample below the horizon). */
    double pdf_w;
    unsigned flags;    /* sunlit_material_flags */
} sunlit_material_sample;

SUNLIT_API void sunlit_material_sample_init(sunlit_material_sample *sample);

/* f_s(wi -> wo) |cos theta_i| (RGB, 1/sr), delta components excluded.
 * Fails on NULL, non-finite or non-unit (|1 - |w|| > 1e-3) directions.
 * Thread-safe. */
SUNLIT_API sunlit_status sunlit_material_evaluate(const sunlit_material *material,
                                                  const double wo[3], const double wi[3],
                                                  double value_rgb[3]);
/* The density (per steradian) with which sunlit_material_sample draws wi
 * for wo, delta lobes excluded. Thread-safe. */
SUNLIT_API sunlit_status sunlit_material_pdf(const sunlit_material *material,
                                             const double wo[3], const double wi[3],
                                             double *pdf_w);
/* Draw wi for wo from (u1, u2, u3) in [0, 1) (u3 chooses the lobe).
 * out->size must be set (sunlit_material_sample_init). Thread-safe. */
SUNLIT_API sunlit_status sunlit_material_sample_direction(const sunlit_material *material,
                                                          const double wo[3], double u1,
                                                          double u2, double u3,
                                                          sunlit_material_sample *out);
/* Emitted radiance towards wo (RGB, the units of emission_rgb). */
SUNLIT_API sunlit_status sunlit_material_emission(const sunlit_material *material,
                                                  const double wo[3], double rgb[3]);

/* ---- textures and shading programs (module shading) ---------------------- */

/* A material's inputs can vary over the surface: a shading program, run at
 * every hit from the hit's attributes (UV maps, tangents, colour
 * attributes, positions, normals, the viewing direction), computes values
 * into registers, and the material's fields read them (sunlit_material_params'
 * *_input fields). This is the split of pbrt-v4 (Material::GetBSDF with a
 * texture evaluator) and Mitsuba 3 (BSDF(si)): a material is a compiled
 * description of its inputs plus a BSDF model, turned into a BSDF per hit.
 *
 * The programs are what Blender's shader node graphs compile to (the
 * add-on's compiler, docs/addon.md, "Node graphs"): every opcode below is one
 * node, or one mode of it, with the formula Blender and Cycles give it
 * (intern/cycles/kernel/svm/, a header per node), cited at each opcode in
 * native/src/shading/. Values are float4 registers (colours RGBA, vectors
 * XYZ and 0, scalars in .x).
 *
 * Image textures are held by OpenImageIO's TextureSystem and its image
 * cache (read on demand, thread-safe; 8-bit images stay 8-bit in memory);
 * an untiled image, pinned whole in the cache on its first lookup, is
 * filtered by the library itself with Cycles' CPU interpolation (faster
 * than the TextureSystem's per-call tile search, and Cycles' numbers
 * exactly); a tiled file is filtered by the TextureSystem (docs/rendering.md,
 * "Textures"). */

/* An image texture (reference counted; caller destroys). */
typedef struct sunlit_texture sunlit_texture;

/* How the stored values become the texture's output (Blender's image
 * colour space). */
typedef enum sunlit_texture_colorspace {
    /* sRGB-encoded colour: interpolated as stored, then decoded (IEC
     * 61966-2-1), as Cycles does with 8-bit sRGB images. Alpha is not
     * decoded. */
    SUNLIT_TEXTURE_SRGB = 0,
    /* Scene-linear colour (EXR, HDR, "Linear Rec.709"): as stored. */
    SUNLIT_TEXTURE_LINEAR = 1,
    /* Non-colour data (normal maps, roughness, ORM): as stored. */
    SUNLIT_TEXTURE_DATA = 2
} sunlit_texture_colorspace;

/* How the file's alpha relates to its colour (Blender's alpha mode). */
typedef enum sunlit_texture_alpha {
    SUNLIT_TEXTURE_ALPHA_STRAIGHT = 0,      /* colour not multiplied by alpha */
    /* Colour multiplied by alpha in the file: divided by it after the
     * lookup (where alpha > 0), so the output is straight. */
    SUNLIT_TEXTURE_ALPHA_PREMULTIPLIED = 1,
    /* The alpha channel holds other data (packed masks): returned as is,
     * and colour as stored. */
    SUNLIT_TEXTURE_ALPHA_CHANNEL_PACKED = 2,
    SUNLIT_TEXTURE_ALPHA_IGNORE = 3         /* alpha reads 1 */
} sunlit_texture_alpha;

typedef struct sunlit_texture_params {
    size_t size; /* set by sunlit_texture_params_init */
    /* An image file OpenImageIO reads (PNG, JPEG, TGA, TIFF, EXR, HDR, ...;
     * UTF-8). NULL when the pixels are given below. */
    const char *path;
    /* Or pixels in memory (Blender's generated, packed-and-decoded or
     * painted images), copied at create: width x height pixels of
     * `channels` (1..4) values, rows from the BOTTOM of the image up
     * (Blender's order), as float (bits_per_channel 32) or as bytes
     * (bits_per_channel 8: value / 255; kept 8-bit in memory). */
    int width, height, channels;
    int bits_per_channel;
    const void *pixels;
    sunlit_texture_colorspace colorspace;
    sunlit_texture_alpha alpha;
} sunlit_texture_params;

/* Defaults: no file, no pixels, SRGB, STRAIGHT. */
SUNLIT_API void sunlit_texture_params_init(sunlit_texture_params *params);

/* A new texture (caller destroys). A file is opened and its header read
 * here, so a missing, unreadable or non-image file fails now with a
 * message naming it (SUNLIT_ERROR_IO / SUNLIT_ERROR_FORMAT); its pixels are
 * read on demand, tile by tile, by the shared texture cache. */
SUNLIT_API sunlit_status sunlit_texture_create(const sunlit_texture_params *params,
                                               sunlit_texture **out);
SUNLIT_API void sunlit_texture_destroy(sunlit_texture *texture);
/* Reference counting (programs retain their textures). Thread-safe. */
SUNLIT_API void sunlit_texture_retain(sunlit_texture *texture);
SUNLIT_API void sunlit_texture_release(sunlit_texture *texture);

/* Blender's Image Texture interpolation (Cycles' meanings: Closest = the
 * nearest texel, Linear = bilinear, Cubic and Smart = uniform cubic
 * B-spline, as Cycles' CPU kernel). */
typedef enum sunlit_texture_interpolation {
    SUNLIT_INTERPOLATION_LINEAR = 0,
    SUNLIT_INTERPOLATION_CLOSEST = 1,
    SUNLIT_INTERPOLATION_CUBIC = 2,
    SUNLIT_INTERPOLATION_SMART = 3
} sunlit_texture_interpolation;

/* Blender's Image Texture extension: what lies outside [0, 1]. */
typedef enum sunlit_texture_extension {
    SUNLIT_EXTENSION_REPEAT = 0, /* periodic */
    SUNLIT_EXTENSION_EXTEND = 1, /* the edge texels */
    SUNLIT_EXTENSION_CLIP = 2,   /* transparent black */
    SUNLIT_EXTENSION_MIRROR = 3  /* reflected every period */
} sunlit_texture_extension;

/* The texture's RGBA at Blender coordinates (u, v) (v = 0 the bottom
 * row), after interpolation, colour-space decoding and alpha handling: what
 * an Image Texture node outputs (Color, Alpha). Thread-safe. */
SUNLIT_API sunlit_status sunlit_texture_lookup(const sunlit_texture *texture, double u,
                                               double v,
                                               sunlit_texture_interpolation interpolation,
                                               sunlit_texture_extension extension,
                                               double rgba[4]);

/* The image's size and storage as the texture cache holds it. */
typedef struct sunlit_texture_info {
    size_t size; /* set by sunlit_texture_info_init */
    int width, height, channels;
    int bits_per_channel;   /* as stored in memory: 8, 16 or 32 */
    int64_t image_bytes;    /* width x height x channels x bits / 8 */
} sunlit_texture_info;
SUNLIT_API void sunlit_texture_info_init(sunlit_texture_info *info);
SUNLIT_API sunlit_status sunlit_texture_get_info(const sunlit_texture *texture,
                                                 sunlit_texture_info *info);

/* Bytes of pixels the shared texture cache holds now (OpenImageIO's
 * stat:cache_memory_used), for memory budgets. Thread-safe. */
SUNLIT_API sunlit_status sunlit_texture_cache_memory(int64_t *bytes);

/* What an INPUT opcode reads at the hit (world frame unless named). */
typedef enum sunlit_shader_input {
    SUNLIT_INPUT_POSITION = 0,          /* the hit point, world (Geometry > Position) */
    SUNLIT_INPUT_NORMAL = 1,            /* the interpolated (shading) normal, towards the viewer's side of the face */
    SUNLIT_INPUT_GEOMETRIC_NORMAL = 2,  /* the face normal, same side */
    SUNLIT_INPUT_INCOMING = 3,          /* unit, from the hit towards the viewer (Geometry > Incoming) */
    SUNLIT_INPUT_UV = 4,                /* the mesh's default UV map (x, y, 0) */
    SUNLIT_INPUT_OBJECT = 5,            /* the hit in the object's frame (Texture Coordinate > Object) */
    SUNLIT_INPUT_GENERATED = 6,         /* the object-frame hit in its texture space, [0, 1]^3 over the bounding box */
    SUNLIT_INPUT_BACKFACING = 7,        /* 1 when the ray hit the face's back, else 0 */
    SUNLIT_INPUT_OBJECT_NORMAL = 8,     /* the shading normal in the object's frame */
    SUNLIT_INPUT_COUNT
} sunlit_shader_input;

/* The operations. Registers: in[k] are read (-1: zero), out is written. */
typedef enum sunlit_shader_opcode {
    /* out = constant. */
    SUNLIT_OP_CONSTANT = 0,
    /* out = the hit's value named by mode (sunlit_shader_input).
     * constant[0] = 1 or 2 reads it at the hit moved a pixel's footprint
     * along the surface in one of two directions (the height samples of
     * a Bump, as Cycles' ray differentials give them); 0 at the hit. */
    SUNLIT_OP_INPUT = 1,
    /* out = the mesh attribute attribute_names[resource] at the hit,
     * interpolated (mode 0: a generic one, e.g. a UV map (x, y, 0, 0) or a
     * colour attribute (r, g, b, a); mode 1: the tangent of that UV map,
     * world frame, w its bitangent sign); missing: (0, 0, 0, 0), as Cycles.
     * constant[0]: the shift, as INPUT's. */
    SUNLIT_OP_ATTRIBUTE = 2,
    /* out = textures[resource] at in[0].xy (Blender UV), mode =
     * interpolation | extension << 4: (r, g, b, alpha). With mode bit 8
     * (UDIM tiles), resource is instead an offset into data: a count n,
     * then n pairs (tile number, texture index); the tile 1001 + floor(u)
     * + 10 floor(v) is looked up at the fractional UV, and a UV on no
     * tile reads (0, 0, 0, 0). */
    SUNLIT_OP_IMAGE = 3,
    /* out.x = Math node operation `mode` (sunlit_math_operation) of
     * in[0].x, in[1].x, in[2].x; constant[0] != 0 clamps to [0, 1]. */
    SUNLIT_OP_MATH = 4,
    /* out = Vector Math operation `mode` (sunlit_vector_math_operation) of
     * in[0], in[1], in[2] (xyz) and the scale in[3].x. */
    SUNLIT_OP_VECTOR_MATH = 5,
    /* out.rgb = Mix (colour) blend `mode` (sunlit_blend_mode) of in[1]
     * (A) and in[2] (B) by factor in[0].x (clamped to [0, 1] first when
     * constant[0] != 0); constant[1] != 0 clamps the result; alpha from A. */
    SUNLIT_OP_MIX_COLOR = 6,
    /* out = in[1] + (in[2] - in[1]) * in[0] per component (Mix float and
     * vector, the vector factor per component; a scalar factor is given as
     * a register with it in every component). */
    SUNLIT_OP_MIX_LINEAR = 7,
    /* out[k] = in[k][c_k]: component c_k = (mode >> 2k) & 3 of register
     * in[k] (-1: 0). Separate and Combine nodes. */
    SUNLIT_OP_SWIZZLE = 8,
    /* Colour models on in[0].rgb, mode: 0 RGB -> HSV, 1 HSV -> RGB, 2 RGB ->
     * HSL, 3 HSL -> RGB (Blender's rgb_to_hsv and hsl, hue in [0, 1]). */
    SUNLIT_OP_COLOR_MODEL = 9,
    /* Hue/Saturation/Value: in[0] = (hue, saturation, value, factor),
     * in[1] the colour. */
    SUNLIT_OP_HUE_SATURATION = 10,
    /* Bright/Contrast: in[0] colour, in[1] = (bright, contrast). */
    SUNLIT_OP_BRIGHT_CONTRAST = 11,
    /* Gamma: in[0] colour, in[1].x gamma (channels > 0 only). */
    SUNLIT_OP_GAMMA = 12,
    /* Invert: in[0].x factor, in[1] colour. */
    SUNLIT_OP_INVERT = 13,
    /* Map Range (float): in[0].x value, in[1] = (from min, from max, to
     * min, to max), in[2].x steps; mode 0 linear, 1 stepped, 2 smoothstep,
     * 3 smootherstep; constant[0] != 0 clamps (linear and stepped). */
    SUNLIT_OP_MAP_RANGE = 14,
    /* Clamp: in[0].x value, in[1] = (min, max); mode 0 min-max, 1 range
     * (either order). */
    SUNLIT_OP_CLAMP = 15,
    /* ColorRamp: in[0].x the factor, clamped to [0, 1]; data[resource ..]
     * holds constant[0] (2 .. 4096) RGBA samples of the ramp at factors
     * k / (count - 1) (the add-on samples Blender's own ColorRamp.evaluate,
     * as Cycles bakes its ramp table); mode 0 linear between samples, 1 the
     * sample at or below (Constant interpolation). out = (r, g, b, alpha). */
    SUNLIT_OP_COLOR_RAMP = 16,
    /* Curves (RGB Curves, Vector Curves, Float Curve): data[resource ..]
     * holds constant[0] (2 .. 4096) RGBA samples of the per-channel curves
     * at x = constant[1] + k / (count - 1) (constant[2] - constant[1]),
     * each channel of in[1] looked up in its own column, linear between
     * samples and extrapolated along the end segments (Cycles'
     * rgb_ramp_lookup with extrapolation); out = in[1] + in[0].x (curve -
     * in[1]) for x, y, z; out.w = in[1].w. */
    SUNLIT_OP_CURVES = 17,
    /* Normal Map: in[0] the map's colour, in[1].x the strength; mode
     * 0 tangent space (the tangent attribute_names[resource]), 1 object, 2
     * world (colour * 2 - 1 in each), 3 Blender object and 4 Blender world
     * (y and z negated); out the shading normal, world, unit. */
    SUNLIT_OP_NORMAL_MAP = 18,
    /* Fresnel: in[0].x the IOR, in[1] a normal (-1: the shading normal). */
    SUNLIT_OP_FRESNEL = 19,
    /* Layer Weight: in[0].x the blend, in[1] a normal (-1: shading);
     * out = (fresnel, facing). */
    SUNLIT_OP_LAYER_WEIGHT = 20,
    /* Mapping: in[0] the vector, in[1] location, in[2] rotation (XYZ Euler,
     * radians), in[3] scale; mode 0 point, 1 texture, 2 vector, 3 normal. */
    SUNLIT_OP_MAPPING = 21,
    /* Checker Texture: in[0] vector, in[1] colour 1, in[2] colour 2, in[3].x
     * scale; out = colour, out.w the factor. */
    SUNLIT_OP_CHECKER = 22,
    /* Gradient Texture: in[0] vector; mode 0 linear, 1 quadratic, 2 easing,
     * 3 diagonal, 4 spherical, 5 quadratic sphere, 6 radial; out.x. */
    SUNLIT_OP_GRADIENT = 23,
    /* Procedural textures, 3D, as Blender defines them (Cycles
     * kernel/svm/noise_texture.h, voronoi.h, wave.h, brick.h, musgrave.h;
     * native/src/shading/procedural.c). */
    /* Noise: in[0] vector, in[1] = (scale, detail, roughness, distortion),
     * in[2].x lacunarity (Blender 4.0+; 2 before); mode bit 0: normalize
     * (always on before 4.0). out = (colour r, g, b, factor). */
    SUNLIT_OP_NOISE = 24,
    /* Voronoi F1: in[0] vector, in[1] = (scale, randomness, Minkowski
     * exponent); mode = metric (0 Euclidean, 1 Manhattan, 2 Chebychev, 3
     * Minkowski) | output << 4 (0: (colour, distance), 1: (position,
     * distance)) | hash << 8 (0: Blender before 5.0; 1: 5.0 and later,
     * whose cell hash changed, so the pattern differs). */
    SUNLIT_OP_VORONOI = 25,
    /* Wave: in[0] vector, in[1] = (scale, distortion, detail, detail
     * scale), in[2] = (detail roughness, phase offset); mode = type (0
     * bands, 1 rings) | direction << 4 (bands: 0 X, 1 Y, 2 Z, 3 diagonal;
     * rings: 0 X, 1 Y, 2 Z, 3 spherical) | profile << 8 (0 sine, 1 saw, 2
     * triangle). out = (colour, factor). */
    SUNLIT_OP_WAVE = 26,
    /* Brick: in[0] vector, in[1] colour 1, in[2] colour 2, in[3] mortar
     * colour; constant = (offset, offset frequency, squash, squash
     * frequency); data[resource .. + 6] = (scale, mortar size, mortar
     * smooth, bias, brick width, row height). out = (colour, factor). */
    SUNLIT_OP_BRICK = 27,
    /* Musgrave (Blender before 4.1): in[0] vector, in[1] = (scale, detail,
     * dimension, lacunarity), in[2] = (offset, gain); mode 0 fBM, 1
     * multifractal, 2 ridged multifractal, 3 hybrid multifractal, 4
     * hetero terrain. out.x. */
    SUNLIT_OP_MUSGRAVE = 28,
    /* Bump (Cycles svm_node_set_bump): in[0] = (height at the hit, at
     * shift 1, at shift 2) (the height's ops emitted three times, the
     * copies' INPUT and ATTRIBUTE ops shifted), in[1] = (strength,
     * distance), in[2] the normal to perturb (-1: the shading normal;
     * a Normal Map's output chains); mode 1 inverts. out the normal. */
    SUNLIT_OP_BUMP = 29,
    /* Tangent (Cycles svm_node_tangent; Geometry > Tangent is mode 2 on
     * the Generated coordinates): out = N x normalize(D x N), N the
     * interpolated normal on the viewer's side, D in the world frame.
     * Modes 0, 1, 2: radial about the object's X, Y, Z axis through in[0]
     * (the generated coordinates g): D = (0, -(g.z - 0.5), g.y - 0.5),
     * (-(g.z - 0.5), 0, g.x - 0.5), (-(g.y - 0.5), g.x - 0.5, 0) in the
     * object frame, taken to the world as normals are; mode 3: D = in[0],
     * already in the world frame (a UV map's tangent, ATTRIBUTE mode 1).
     * A zero D gives (0, 0, 0). Appended in 0.3. */
    SUNLIT_OP_TANGENT = 30,
    SUNLIT_OP_COUNT
} sunlit_shader_opcode;

/* The Math node's operations, numbered as this header lists them (the
 * add-on maps Blender's names). */
typedef enum sunlit_math_operation {
    SUNLIT_MATH_ADD = 0, SUNLIT_MATH_SUBTRACT, SUNLIT_MATH_MULTIPLY, SUNLIT_MATH_DIVIDE,
    SUNLIT_MATH_MULTIPLY_ADD, SUNLIT_MATH_POWER, SUNLIT_MATH_LOGARITHM, SUNLIT_MATH_SQRT,
    SUNLIT_MATH_INVERSE_SQRT, SUNLIT_MATH_ABSOLUTE, SUNLIT_MATH_EXPONENT, SUNLIT_MATH_MINIMUM,
    SUNLIT_MATH_MAXIMUM, SUNLIT_MATH_LESS_THAN, SUNLIT_MATH_GREATER_THAN, SUNLIT_MATH_SIGN,
    SUNLIT_MATH_COMPARE, SUNLIT_MATH_SMOOTH_MIN, SUNLIT_MATH_SMOOTH_MAX, SUNLIT_MATH_ROUND,
    SUNLIT_MATH_FLOOR, SUNLIT_MATH_CEIL, SUNLIT_MATH_TRUNC, SUNLIT_MATH_FRACT,
    SUNLIT_MATH_MODULO, SUNLIT_MATH_FLOORED_MODULO, SUNLIT_MATH_WRAP, SUNLIT_MATH_SNAP,
    SUNLIT_MATH_PINGPONG, SUNLIT_MATH_SINE, SUNLIT_MATH_COSINE, SUNLIT_MATH_TANGENT,
    SUNLIT_MATH_ARCSINE, SUNLIT_MATH_ARCCOSINE, SUNLIT_MATH_ARCTANGENT, SUNLIT_MATH_ARCTAN2,
    SUNLIT_MATH_SINH, SUNLIT_MATH_COSH, SUNLIT_MATH_TANH, SUNLIT_MATH_RADIANS,
    SUNLIT_MATH_DEGREES,
    SUNLIT_MATH_OPERATION_COUNT
} sunlit_math_operation;

typedef enum sunlit_vector_math_operation {
    SUNLIT_VMATH_ADD = 0, SUNLIT_VMATH_SUBTRACT, SUNLIT_VMATH_MULTIPLY, SUNLIT_VMATH_DIVIDE,
    SUNLIT_VMATH_MULTIPLY_ADD, SUNLIT_VMATH_CROSS_PRODUCT, SUNLIT_VMATH_PROJECT,
    SUNLIT_VMATH_REFLECT, SUNLIT_VMATH_REFRACT, SUNLIT_VMATH_FACEFORWARD,
    SUNLIT_VMATH_DOT_PRODUCT, SUNLIT_VMATH_DISTANCE, SUNLIT_VMATH_LENGTH, SUNLIT_VMATH_SCALE,
    SUNLIT_VMATH_NORMALIZE, SUNLIT_VMATH_ABSOLUTE, SUNLIT_VMATH_POWER, SUNLIT_VMATH_SIGN,
    SUNLIT_VMATH_MINIMUM, SUNLIT_VMATH_MAXIMUM, SUNLIT_VMATH_FLOOR, SUNLIT_VMATH_CEIL,
    SUNLIT_VMATH_FRACTION, SUNLIT_VMATH_MODULO, SUNLIT_VMATH_WRAP, SUNLIT_VMATH_SNAP,
    SUNLIT_VMATH_SINE, SUNLIT_VMATH_COSINE, SUNLIT_VMATH_TANGENT,
    SUNLIT_VMATH_OPERATION_COUNT
} sunlit_vector_math_operation;

/* Blender's colour blend modes (Mix node, MixRGB). */
typedef enum sunlit_blend_mode {
    SUNLIT_BLEND_MIX = 0, SUNLIT_BLEND_DARKEN, SUNLIT_BLEND_MULTIPLY, SUNLIT_BLEND_BURN,
    SUNLIT_BLEND_LIGHTEN, SUNLIT_BLEND_SCREEN, SUNLIT_BLEND_DODGE, SUNLIT_BLEND_ADD,
    SUNLIT_BLEND_OVERLAY, SUNLIT_BLEND_SOFT_LIGHT, SUNLIT_BLEND_LINEAR_LIGHT,
    SUNLIT_BLEND_DIFFERENCE, SUNLIT_BLEND_EXCLUSION, SUNLIT_BLEND_SUBTRACT, SUNLIT_BLEND_DIVIDE,
    SUNLIT_BLEND_HUE, SUNLIT_BLEND_SATURATION, SUNLIT_BLEND_COLOR, SUNLIT_BLEND_VALUE,
    SUNLIT_BLEND_MODE_COUNT
} sunlit_blend_mode;

typedef struct sunlit_shader_op {
    size_t size;      /* set by sunlit_shader_op_init; every op the same */
    int32_t opcode;   /* sunlit_shader_opcode */
    int32_t mode;     /* the opcode's variant (see each) */
    int32_t out;      /* register written, [0, register_count) */
    int32_t in[4];    /* registers read, or -1 */
    int32_t resource; /* texture, attribute or data index (see each) */
    float constant[4];
} sunlit_shader_op;

typedef struct sunlit_shader_program {
    size_t size; /* set by sunlit_shader_program_init */
    /* Run in order, op_count of them (1 .. 65536); the array's stride is
     * ops[0].size. */
    const sunlit_shader_op *ops;
    int op_count;
    int register_count;          /* 1 .. 1024 float4 registers, zero at the start */
    /* The textures IMAGE ops read by index (retained by the program). */
    sunlit_texture *const *textures;
    int texture_count;
    /* Mesh attributes ATTRIBUTE and NORMAL_MAP ops read by index, by name
     * (UTF-8; "" = the mesh's default UV map and its tangent). */
    const char *const *attribute_names;
    int attribute_count;
    const float *data;           /* ramp and curve tables (copied) */
    int64_t data_count;
    /* The fraction of the ray's footprint that Bump's height samples lie
     * apart (its surface offsets; Cycles reads them at P + w dP): Blender
     * 4.1+'s Bump Filter Width, default 0.1; Cycles before 4.1 took the
     * whole differential, 1. A finite difference over a whole footprint
     * flattens bumps finer than a few pixels. (0, 1]; default 1.
     * Appended in 0.3. */
    double bump_filter_width;
} sunlit_shader_program;

/* Defaults: CONSTANT 0 into register 0, no inputs (-1), resource 0. */
SUNLIT_API void sunlit_shader_op_init(sunlit_shader_op *op);
SUNLIT_API void sunlit_shader_program_init(sunlit_shader_program *program);

/* A compiled program (reference counted; caller destroys; the type is
 * declared with the materials, which read it). Every op is checked here
 * (its opcode, mode, registers, resource and data ranges), with a message
 * naming the op's index. */
SUNLIT_API sunlit_status sunlit_shader_create(const sunlit_shader_program *program,
                                              sunlit_shader **out);
SUNLIT_API void sunlit_shader_destroy(sunlit_shader *shader);
SUNLIT_API void sunlit_shader_retain(sunlit_shader *shader);
SUNLIT_API void sunlit_shader_release(sunlit_shader *shader);

/* A hit as the program sees it, for running a program outside a render
 * (tests, previews). Directions unit, world frame. */
typedef struct sunlit_shading_point {
    size_t size; /* set by sunlit_shading_point_init */
    double position[3], normal[3], geometric_normal[3], incoming[3];
    double uv[2];
    double object_position[3], generated[3], object_normal[3];
    int backfacing;
    /* The value of each of the program's attributes (attribute_count x 4),
     * and of their tangents (world, w the sign), or NULL (zeros). */
    const double *attributes;
    const double *tangents;
} sunlit_shading_point;
SUNLIT_API void sunlit_shading_point_init(sunlit_shading_point *point);

/* Run the program at `point` and copy its registers into
 * registers[register_count x 4]. Thread-safe. */
SUNLIT_API sunlit_status sunlit_shader_evaluate(const sunlit_shader *shader,
                                                const sunlit_shading_point *point,
                                                double *registers, int register_count);

/* ---- the environment: the panorama and its parallel lights (module environment) ---- */

/* What a renderer lights a scene with, built in memory from a panorama and
 * (optionally) its extraction, with no file in between:
 *   - the lighting map: the residual (the extraction applied: the sources'
 *     pixels replaced) or, with no extraction, the map itself;
 *   - what camera rays see: always the original map, so the background
 *     keeps its sun;
 *   - the parallel lights: one per source of the extraction, in world
 *     space, each a cone of its disc's angular radius (disc_radius_deg,
 *     the disc that casts the shadow; 0 = a delta light) carrying its RGB
 *     irradiance at normal incidence;
 *   - the importance sampler of the lighting map over luminance x solid
 *     angle (docs/rendering.md, "The environment").
 * Pixels follow the validity rule of the analyses (docs/detection.md,
 * "Which pixels count"): NaN, Inf and pixels of negative luminance are
 * black, negative channels of the others are 0, in the lookups and the
 * sampler's weights alike. Lookups take the nearest pixel by default, so
 * the density is constant over each pixel and matches the lookup exactly;
 * under Linear or Cubic interpolation (sunlit_environment_params.
 * interpolation) every lookup reads the interpolated map and the density,
 * still constant per pixel, covers the interpolation's footprint.
 *
 * Frames: the panorama's own directions (the image frame, that of
 * sunlit_equirect_direction and of sunlit_source.direction) become world
 * directions through a rotation R: world = R * image. Blender's world
 * Mapping node (type Point) with Z rotation theta shows the pixel at image
 * direction d along Rz(-theta) d (see "HDRI azimuth" in the correct
 * section): R = Rz(-theta), which sunlit_environment_rotation_z builds, and
 * a source at image azimuth A is lit from world azimuth A + theta. A
 * Mapping node of type Texture applies the inverse: take -theta.
 *
 * Units: radiance in map units (cd/m^2 times 1 / nits_per_unit), times the
 * strength; irradiance in map units x sr; pdf_w per steradian. */
typedef struct sunlit_environment sunlit_environment;

/* The largest environment strength, the figure of the lamps' bound on
 * colour x power (sunlit_lamp_params): it keeps everything the environment
 * computes in double finite (a map's power is at most 4 pi x FLT_MAX =
 * 4.3e39 per unit strength, the lights' irradiance likewise) and leaves
 * eight orders of magnitude below FLT_MAX for a map of pixels about 1.
 * Below it a bright map can still pass float in the integrator (pixel x
 * strength x the path's factors): those terms are dropped and counted
 * (sunlit_render_stats.dropped_contributions). */
#define SUNLIT_ENVIRONMENT_MAX_STRENGTH 1e30

typedef struct sunlit_environment_params {
    size_t size;         /* sizeof(sunlit_environment_params), set by _init */
    /* world = rotation * image direction; row-major 3x3, orthonormal with
     * determinant +1 (within 1e-6). */
    double rotation[9];
    /* Multiplies everything: the map (lighting and camera) and the lights;
     * Blender's Background Strength. In [0, SUNLIT_ENVIRONMENT_MAX_STRENGTH].
     * The product with a pixel is carried in float by the integrator: a
     * pixel x strength past FLT_MAX (3.4e38) lights nothing and is counted
     * in sunlit_render_stats.dropped_contributions. */
    double strength;
    /* 1: light with the residual and the parallel lights (when an
     * extraction is given); 0: light with the original map and no lights,
     * the baseline "extraction off" (the extraction is then ignored). */
    int use_extraction;
    /* The correction's scale (sunlit_compensation.scale,
     * sunlit_reconstruction.scale): multiplies the lights' irradiance, as
     * sunlit_correct_scaled_sources applies it, and what camera rays see of
     * the sources (the pixels the extraction changed become residual +
     * scale x (original - residual)), so that a mirror reflects the sun
     * that lights the scene. The lighting map is not scaled. Finite, >= 0. */
    double source_scale;
    /* How every lookup of the map reads it (camera rays, escaped rays and
     * the sampler's rgb alike): Blender's Environment Texture
     * interpolation, a sunlit_texture_interpolation value (declared with
     * the textures above) with Cycles' meanings: SUNLIT_INTERPOLATION_CLOSEST
     * (1, the default) the pixel containing the direction; _LINEAR (0)
     * bilinear between the four pixel centres around it; _CUBIC (2) and
     * _SMART (3) the uniform cubic B-spline over 4 x 4 centres (Smart is
     * Cubic, as Cycles' CPU kernel reads it). Both axes wrap periodically,
     * as Cycles' environment image does (docs/rendering.md, "The
     * environment"). Under Linear and Cubic the sampler's weights cover
     * the interpolation's footprint, so that every direction with radiance
     * has a density > 0. The parallel lights are not affected. */
    sunlit_texture_interpolation interpolation;
} sunlit_environment_params;

/* Defaults: identity rotation, strength 1, use_extraction 1, source_scale
 * 1, interpolation SUNLIT_INTERPOLATION_CLOSEST. */
SUNLIT_API void sunlit_environment_params_init(sunlit_environment_params *params);

/* R = Rz(-hdri_rotation_deg) (row-major) for a panorama shown with
 * Blender's Mapping node Z rotation (type Point) of hdri_rotation_deg, the
 * "HDRI azimuth" of the correct section. Pure, thread-safe. */
SUNLIT_API void sunlit_environment_rotation_z(double hdri_rotation_deg, double rotation[9]);

/* A panorama seen through a general Blender Mapping node, resampled into
 * the world frame: *out (out_width x out_height, both 0 for the map's own
 * size; the map's nits_per_unit; the caller destroys it) holds at each
 * pixel, of world direction d at its centre,
 * the map's value at the image direction normalize(linear * d + offset)
 * (linear row-major 3 x 3, both finite; any matrix, singular or not),
 * read with `interpolation` (a sunlit_texture_interpolation: Cycles'
 * Closest, Linear, Cubic; Smart = Cubic) and both axes wrapped, under
 * the validity rule (invalid pixels black, negative channels 0). That is
 * how Cycles' Environment Texture reads a vector from a Mapping node
 * (Point: linear = R S, offset = location; Texture: linear = S^-1 R^T,
 * offset = -S^-1 R^T location; Vector: R S, offset 0; Normal: R S^-1,
 * offset 0, with R the Euler XYZ rotation Rz Ry Rx and S the diagonal
 * scale). The result lights a scene as a map with the identity rotation.
 * A direction whose vector is 0 reads Cycles' (u, v) of a zero vector.
 * For a rigid mapping (linear a positive multiple of a rotation, offset 0)
 * sunlit_environment_params.rotation = that rotation's transpose gives the
 * same picture without resampling. A result finer than the map keeps
 * the resampling's own blur (the environment's lookup on top of the
 * texture's) small against the map's pixels. SUNLIT_ERROR_INVALID_ARGUMENT
 * for a NULL argument, a non-finite entry, an unknown interpolation, or
 * one size 0 and not the other, a negative one or over 2^31 pixels.
 * Thread-safe. */
SUNLIT_API sunlit_status sunlit_equirect_remap(const sunlit_image *map, const double linear[9],
                                               const double offset[3],
                                               sunlit_texture_interpolation interpolation,
                                               int out_width, int out_height,
                                               sunlit_image **out);

/* Build an environment from `map` (any size from 1 x 1 to 2^31 pixels)
 * and `extraction` (from sunlit_detect on that map, or NULL for none);
 * params NULL = the defaults. Lights: sunlit_correct_scaled_sources(extraction,
 * source_scale) (so a source of implausible colour takes its luminance in
 * daylight_rgb), times strength, directions rotated once into the world.
 * Ownership: everything needed is copied; map and extraction may be
 * destroyed right after the call. Memory: 12 bytes per pixel for the
 * lighting map, 4 bytes per pixel of sampling data (plus 24 bytes per row),
 * and 20 bytes per pixel the extraction changed. A map that gives no light
 * (black, or only invalid pixels) is accepted: its sampler reports zero
 * power. SUNLIT_ERROR_INVALID_ARGUMENT for a NULL map or out, an
 * extraction of another map's size, a rotation that is not one, a
 * strength outside [0, SUNLIT_ENVIRONMENT_MAX_STRENGTH], or a negative or
 * non-finite source scale. *out receives a new
 * handle the caller destroys. Thread-safe (no shared state). */
SUNLIT_API sunlit_status sunlit_environment_create(const sunlit_image *map,
                                                   const sunlit_extraction *extraction,
                                                   const sunlit_environment_params *params,
                                                   sunlit_environment **out);

SUNLIT_API void sunlit_environment_destroy(sunlit_environment *environment);
/* Reference counting, as for images: _destroy releases the creator's
 * reference; a scene retains the environment it is given. Thread-safe. */
SUNLIT_API void sunlit_environment_retain(sunlit_environment *environment);
SUNLIT_API void sunlit_environment_release(sunlit_environment *environment);

/* What an environment holds (plain data; start with
 * sunlit_environment_info_init). */
typedef struct sunlit_environment_info {
    size_t size;            /* sizeof(sunlit_environment_info), set by _init */
    int width, height;      /* of the map */
    int light_count;
    int uses_extraction;    /* 1: lighting is the residual plus the lights */
    double nits_per_unit;   /* the map's: cd/m^2 per map unit */
    /* Light selection: the lighting map's power, strength x sum of
     * luminance x pixel solid angle (map units x sr, the integral of
     * luminance over the sphere: 0 for a map that gives no light), and the
     * lights' power, the sum of the luminance of their irradiance (the same
     * unit). camera_map_power is the same integral over what camera rays
     * see (the original map). */
    double map_power;
    double lights_power;
    double camera_map_power;
    int64_t changed_pixels;  /* pixels where camera rays and lighting differ */
    size_t sampler_bytes;    /* the sampling tables */
    size_t total_bytes;      /* everything the handle holds */
} sunlit_environment_info;

SUNLIT_API void sunlit_environment_info_init(sunlit_environment_info *info);
/* Fill *info (its size set by _init). Thread-safe (const). */
SUNLIT_API sunlit_status sunlit_environment_get_info(const sunlit_environment *environment,
                                                     sunlit_environment_info *info);

/* Radiance along world_dir (non-zero, finite; need not be unit), RGB,
 * strength applied: what lights the scene (camera_ray 0: the lighting
 * map, without the lights) or what a camera ray sees (camera_ray 1: the
 * original map), under the environment's interpolation (the nearest pixel
 * by default). Thread-safe (const). */
SUNLIT_API sunlit_status sunlit_environment_eval(const sunlit_environment *environment,
                                                 const double world_dir[3], int camera_ray,
                                                 double rgb[3]);

/* Draw a world direction from the lighting map in proportion to luminance
 * x pixel solid angle, from (u1, u2) in [0, 1) (1 is taken as the largest
 * number below it; NaN and numbers outside [0, 1] are refused): the row by the marginal,
 * the pixel by its row's cdf, uniform in solid angle inside the pixel.
 * dir_out: unit; rgb_out: the lighting radiance there (as
 * sunlit_environment_eval with camera_ray 0); *pdf_w_out: the density per
 * steradian, equal to sunlit_environment_pdf(dir_out) exactly. A map that
 * gives no light gives dir (0, 0, 1), rgb 0 and pdf 0 (never NaN). Every
 * pixel of positive luminance has a positive density. Thread-safe
 * (const). */
SUNLIT_API sunlit_status sunlit_environment_sample(const sunlit_environment *environment,
                                                   double u1, double u2, double dir_out[3],
                                                   double rgb_out[3], double *pdf_w_out);

/* The density per steradian with which sunlit_environment_sample draws
 * world_dir (non-zero, finite): the pixel's probability over its solid
 * angle; 0 for black pixels and for a map that gives no light. It
 * integrates to 1 over the sphere. Thread-safe (const). */
SUNLIT_API sunlit_status sunlit_environment_pdf(const sunlit_environment *environment,
                                                const double world_dir[3], double *pdf_w);

/* One parallel light, world space (plain data; start with
 * sunlit_environment_light_init). */
typedef struct sunlit_environment_light {
    size_t size;                /* sizeof(sunlit_environment_light), set by _init */
    double direction[3];        /* unit, towards the light, world frame */
    /* At normal incidence, map units x sr, strength and source_scale
     * applied: the light a plane facing it receives (for a cone as for a
     * delta). */
    double irradiance_rgb[3];
    /* The cone's half-angle, degrees: the source's disc_radius_deg; 0 =
     * a delta light (sharp shadows). */
    double cone_half_angle_deg;
    double solid_angle_sr;      /* 2 pi (1 - cos(half-angle)); 0 for a delta */
    /* Uniform radiance inside the cone, irradiance / (pi sin^2(half-angle))
     * (a uniform disc of that radiance gives exactly irradiance_rgb at
     * normal incidence); 0 for a delta. */
    double radiance_rgb[3];
    double power;               /* luminance of irradiance_rgb (>= 0): selection */
    int source_index;           /* in the extraction (brightest first) */
    int is_sun;                 /* the source's is_sun */
} sunlit_environment_light;

SUNLIT_API void sunlit_environment_light_init(sunlit_environment_light *light);

/* The number of parallel lights (0 for a NULL handle, with no extraction,
 * or with use_extraction 0). Thread-safe (const). */
SUNLIT_API int sunlit_environment_light_count(const sunlit_environment *environment);

/* Copy light `index` into *out (its size set by _init). Thread-safe. */
SUNLIT_API sunlit_status sunlit_environment_get_light(const sunlit_environment *environment,
                                                      int index, sunlit_environment_light *out);

/* Sample light `index` from (u1, u2) in [0, 1): a direction uniform in
 * solid angle inside its cone (the axis itself for a delta), into dir_out
 * (unit, world), the estimator's weight radiance / pdf_w into weight_rgb
 * (for a delta: the irradiance, since a delta has no density; the
 * contribution to a surface is f_r cos(theta) weight_rgb either way) and
 * pdf_w (1 / solid_angle_sr; 0 marks a delta, which no other strategy can
 * reach). Thread-safe (const). */
SUNLIT_API sunlit_status sunlit_environment_light_sample(const sunlit_environment *environment,
                                                         int index, double u1, double u2,
                                                         double dir_out[3],
                                                         double weight_rgb[3], double *pdf_w);

/* For a ray that hits light `index` by another strategy (BSDF sampling):
 * its radiance along world_dir (non-zero, finite), radiance_rgb inside
 * the cone and 0 outside it or for a delta, and the density
 * sunlit_environment_light_sample would have drawn it with (pdf_w, may be
 * NULL; same rule). Thread-safe (const). */
SUNLIT_API sunlit_status sunlit_environment_light_eval(const sunlit_environment *environment,
                                                       int index, const double world_dir[3],
                                                       double radiance_rgb[3], double *pdf_w);

/* ---- scenes: meshes, instances, materials and lamps (module scene) -------- */

/* A scene: what a render traces, built on the Embree device of its
 * sunlit_device. It holds
 *   - meshes: triangle geometry in its own (object) frame, from caller
 *     arrays, each built once into an Embree BVH;
 *   - instances: a mesh placed in the world by a 4x4 transform (Embree
 *     instancing: a thousand wheels share one mesh and one BVH);
 *   - materials: a list the triangles index into (per-triangle material
 *     index into the scene's list);
 *   - lamps: Blender's point, spot, area and sun lamps;
 *   - the environment (sunlit_environment): the panorama and its parallel
 *     lights; none = black.
 * Changes (add, replace, move, remove) are recorded and take effect at
 * sunlit_scene_commit, Embree's idiom: only what changed is rebuilt (a
 * moved instance rebuilds the top level only, a BVH over the instances'
 * boxes; a replaced mesh rebuilds its own BVH only). A render reads the
 * scene as committed when it started: changes may be staged while renders
 * run (they are not seen), but sunlit_scene_commit refuses
 * (SUNLIT_ERROR_BUSY) while a render of the scene is running
 * (started and not yet ended: cancel it or wait for it first), and
 * sunlit_scene_destroy must come after every render of it is destroyed.
 *
 * Ownership: mesh arrays are copied at add/replace (the caller may free
 * them after the call); materials and the environment are retained by the
 * scene, and the BRDF tables and shading programs materials use by their
 * materials (the caller may destroy its handles at once; the scene
 * releases them when destroyed).
 *
 * Ids are small non-negative ints, stable for the life of the scene (a
 * removed id is not reused).
 *
 * Units: positions in scene units (metres in Blender; any scale from 1e-3
 * to 1e4 renders without self-intersection or leaks: ray origins are
 * offset by a few ULPs of the hit point, Waechter & Binder, "A Fast and
 * Robust Method for Avoiding Self-Intersection", Ray Tracing Gems, 2019,
 * ch. 6). Radiance in the environment's units (map units; cd/m^2 when
 * calibrated); lamps give their power in the same units x m^2 x sr
 * (docs/rendering.md, "Lamps"). */
typedef struct sunlit_scene sunlit_scene;

/* A new, empty scene on `device` (NULL = the library's default device,
 * made on first use). The device must outlive the scene. */
SUNLIT_API sunlit_status sunlit_scene_create(sunlit_device *device, sunlit_scene **out);
/* Free the scene, releasing what it retained. No render on it may be
 * running (destroy renders first). NULL is a no-op. */
SUNLIT_API void sunlit_scene_destroy(sunlit_scene *scene);

typedef enum sunlit_attribute_mode {
    SUNLIT_ATTRIBUTE_NONE = 0,       /* absent (flat shading; no UVs) */
    SUNLIT_ATTRIBUTE_PER_VERTEX = 1, /* one per vertex, interpolated */
    SUNLIT_ATTRIBUTE_PER_CORNER = 2  /* three per triangle (Blender's split normals) */
} sunlit_attribute_mode;

typedef enum sunlit_mesh_attribute_kind {
    SUNLIT_MESH_ATTRIBUTE_GENERIC = 0, /* a UV map, a colour attribute, any float attribute */
    /* The tangent of the UV map of the same name: x, y, z (object frame)
     * and the bitangent's sign, 4 components (Blender's calc_tangents,
     * MikkTSpace). A map without one gets a per-face tangent from its UV
     * derivatives at the hit. */
    SUNLIT_MESH_ATTRIBUTE_TANGENT = 1
} sunlit_mesh_attribute_kind;

typedef struct sunlit_mesh_attribute {
    size_t size;                    /* set by sunlit_mesh_attribute_init */
    const char *name;               /* UTF-8, what shading programs ask for */
    sunlit_mesh_attribute_kind kind;
    int components;                 /* 1 .. 4 (TANGENT: 4) */
    sunlit_attribute_mode mode;     /* PER_VERTEX or PER_CORNER */
    const float *data;              /* vertex_count or 3 x triangle_count x components */
} sunlit_mesh_attribute;

SUNLIT_API void sunlit_mesh_attribute_init(sunlit_mesh_attribute *attribute);

typedef struct sunlit_mesh_params {
    size_t size;                   /* set by sunlit_mesh_params_init */
    int64_t vertex_count;          /* 1 .. 2^31 - 1 */
    const float *positions;        /* vertex_count x 3, object frame */
    int64_t triangle_count;        /* 1 .. 2^31 - 1 */
    const uint32_t *indices;       /* triangle_count x 3, counter-clockwise = front */
    sunlit_attribute_mode normal_mode;
    const float *normals;          /* vertex_count x 3 or triangle_count x 9; need not be unit */
    sunlit_attribute_mode uv_mode;
    const float *uvs;              /* vertex_count x 2 or triangle_count x 6 */
    /* Per triangle, an index into the scene's material list (checked at
     * commit against the list's length); NULL = every triangle uses
     * `material`. */
    const uint32_t *material_indices;
    uint32_t material;             /* when material_indices is NULL */
    /* Named attributes the shading programs read (appended in 0.3): UV
     * maps besides the default one, their tangents, colour attributes
     * (copied). */
    int attribute_count;
    const sunlit_mesh_attribute *attributes;
    /* Texture space for generated coordinates (Blender's texspace
     * location and size, object frame): generated = (p - location) /
     * (2 size) + 1/2. size 0 0 0 = the mesh's bounding box (Blender's
     * auto texture space). */
    float texspace_location[3];
    float texspace_size[3];
} sunlit_mesh_params;

/* Defaults: everything 0 / NULL (no normals, no UVs, material 0). */
SUNLIT_API void sunlit_mesh_params_init(sunlit_mesh_params *params);

/* Add a mesh (copied) and return its id in *mesh_id. Degenerate triangles
 * (zero area) are kept but never hit; a NaN or Inf position, one past 1e18
 * scene units (Embree takes no box or ray beyond 1.844e18), an index
 * past vertex_count or a mode without its array is an error naming the
 * first offending vertex or triangle. */
SUNLIT_API sunlit_status sunlit_scene_add_mesh(sunlit_scene *scene,
                                               const sunlit_mesh_params *params,
                                               int *mesh_id);
/* Replace mesh `mesh_id`'s geometry (copied); its instances keep their
 * transforms and show the new geometry after the next commit. */
SUNLIT_API sunlit_status sunlit_scene_replace_mesh(sunlit_scene *scene, int mesh_id,
                                                   const sunlit_mesh_params *params);
/* Remove a mesh and every instance of it. */
SUNLIT_API sunlit_status sunlit_scene_remove_mesh(sunlit_scene *scene, int mesh_id);

/* Place mesh `mesh_id` in the world: object_to_world is a row-major 4x4
 * affine matrix (Blender's matrix_world; last row 0 0 0 1), finite and
 * invertible (|det| of its 3x3 part > 1e-12); mirrored transforms (det < 0)
 * are allowed. *instance_id receives the new instance's id.
 * sunlit_scene_commit refuses, naming the instance, one that takes its
 * mesh past 1e18 scene units in the world. */
SUNLIT_API sunlit_status sunlit_scene_add_instance(sunlit_scene *scene, int mesh_id,
                                                   const double object_to_world[16],
                                                   int *instance_id);
SUNLIT_API sunlit_status sunlit_scene_set_instance_transform(sunlit_scene *scene,
                                                             int instance_id,
                                                             const double object_to_world[16]);
SUNLIT_API sunlit_status sunlit_scene_remove_instance(sunlit_scene *scene, int instance_id);

/* Cycles' per-object Shadow Terminator settings (Blender: Object
 * properties > Shading > Shadow Terminator) for instance `instance_id`,
 * taking effect at the next sunlit_scene_commit (no BVH is rebuilt). A new
 * instance has both 0, which renders as before these settings existed;
 * Blender's defaults are 0.1 and 0, and the add-on always passes the
 * object's values. Both are dimensionless, 0 .. SUNLIT_TERMINATOR_OFFSET_MAX
 * (Blender 3.4 allows 0 .. 1, 5.0 any value >= 0 with 0 .. 1 in the UI).
 *   geometry_offset: the cut-off of the shadow-ray lift (Hanika, "Hacking
 *     the Shadow Terminator", Ray Tracing Gems II, 2021, ch. 4): a shadow
 *     ray from a smooth-shaded triangle (a mesh with normals) whose light
 *     lies within about this cosine of grazing the face or the shading
 *     normal starts on the smooth surface the vertex normals describe
 *     instead of the flat triangle, so the triangles next to it no longer
 *     cut a faceted shadow along the terminator. 0: off. Every shadow ray
 *     (parallel lights, the lighting map, lamps, emissive triangles); the
 *     rays that continue paths are not moved.
 *   shading_offset: s, pushing the terminator towards the light: the
 *     cosine of every reflected direction (the BSDF's value for light and
 *     sampled rays alike) at angle theta from the shading normal is
 *     replaced by cos(theta / (1 - s / 2)), 0 past that angle's 90
 *     degrees; 0: off; 1 darkens to black at 45 degrees; 2 and above: off
 *     (Cycles' multiplier is then negative or infinite).
 * docs/rendering.md, "Where shadow rays start". */
#define SUNLIT_TERMINATOR_OFFSET_MAX 1e6
SUNLIT_API sunlit_status sunlit_scene_set_instance_shadow_terminator(sunlit_scene *scene,
                                                                     int instance_id,
                                                                     double geometry_offset,
                                                                     double shading_offset);

/* Holdout (Blender: Object properties > Visibility > Holdout, and a
 * collection's Holdout in the view layer) for instance `instance_id`,
 * taking effect at the next sunlit_scene_commit (no BVH is rebuilt): 1
 * cuts the instance out of the image as Cycles does. A camera ray that
 * reaches it, directly or through cut-out holes, brings back nothing and
 * takes its sample out of the combined pass's alpha, on an opaque film
 * too (as Cycles): transparent black. Every other ray sees the instance as
 * it is: it casts its shadows, shows in reflections and lights the scene.
 * 0 (a new instance's): rendered. */
SUNLIT_API sunlit_status sunlit_scene_set_instance_holdout(sunlit_scene *scene, int instance_id,
                                                           int holdout);

/* Camera visibility (Blender: Object properties > Visibility > Ray
 * Visibility > Camera) for instance `instance_id`, taking effect at the next
 * sunlit_scene_commit (no BVH is rebuilt). 0: camera rays do not see the
 * instance (Embree's traversal skips it, as Cycles' visibility masks do)
 * and see what lies behind it, a surface coplanar with it included;
 * mirrors and glass seen by the camera show it; every other ray sees
 * it: it casts its shadows, shows in reflections and lights the scene (a
 * reflector card or a light blocker out of the shot). 1 (a new instance's):
 * seen. */
SUNLIT_API sunlit_status sunlit_scene_set_instance_camera_visible(sunlit_scene *scene,
                                                                  int instance_id, int visible);

/* The kinds of bounce ray (sunlit_scene_set_instance_bounce_visible): a
 * ray drawn by a diffuse, a glossy or a transmission lobe (Cycles' closure
 * classes: Lambert, Disney diffuse and sheen are diffuse; conductors,
 * coats, tables and a dielectric's reflection glossy; a refraction
 * transmission). The values are pinned. */
typedef enum sunlit_bounce_ray {
    SUNLIT_BOUNCE_DIFFUSE = 0,
    SUNLIT_BOUNCE_GLOSSY = 1,
    SUNLIT_BOUNCE_TRANSMISSION = 2
} sunlit_bounce_ray;

/* Bounce visibility (Blender: Object properties > Visibility > Ray
 * Visibility > Diffuse, Glossy, Transmission) of instance `instance_id` to
 * the rays of kind `ray`, taking effect at the next sunlit_scene_commit (no
 * BVH is rebuilt). Appended in 0.3. 0: such rays pass the instance
 * (Embree's traversal skips it, as Cycles' visibility masks do) and see
 * what lies behind it; the camera, shadow rays and the other kinds see it.
 * Its emission then lights no lobe of that kind, by either strategy: next-
 * event estimation leaves those lobes out when it draws the instance's
 * triangles (as Cycles' SHADER_EXCLUDE_DIFFUSE, _GLOSSY, _TRANSMIT). 1 (a new
 * instance's): seen. */
SUNLIT_API sunlit_status sunlit_scene_set_instance_bounce_visible(sunlit_scene *scene,
                                                                  int instance_id,
                                                                  sunlit_bounce_ray ray,
                                                                  int visible);

/* Bounce visibility of lamp `lamp_id` (Blender: a light's Object
 * properties > Visibility > Ray Visibility > Diffuse, Glossy,
 * Transmission), taken at the next sunlit_scene_commit. Appended in 0.3.
 * 0: the lamp lights no lobe of kind `ray` (SUNLIT_BOUNCE_DIFFUSE: the
 * diffuse lobes, ...): rays of that kind pass its surface, next-event
 * estimation leaves those lobes out, a sun lamp's disc included; the
 * other lobes see it as before. 1 (a new lamp's): seen by every kind. */
SUNLIT_API sunlit_status sunlit_scene_set_lamp_bounce_visible(sunlit_scene *scene, int lamp_id,
                                                              sunlit_bounce_ray ray,
                                                              int visible);

/* Shadow visibility (Blender: Object properties > Visibility > Ray
 * Visibility > Shadow) for instance `instance_id`, taking effect at the next
 * sunlit_scene_commit (no BVH is rebuilt). 0: shadow rays pass the instance
 * (Embree's traversal skips it), so it casts no shadow, from the sun, the
 * lamps or the sky; it is still seen, reflected and lit. 1 (a new
 * instance's): it casts its shadows. */
SUNLIT_API sunlit_status sunlit_scene_set_instance_shadow_visible(sunlit_scene *scene,
                                                                  int instance_id, int visible);

/* Shadow catcher (Blender: Object properties > Visibility > Shadow
 * Catcher) for instance `instance_id`, taking effect at the next
 * sunlit_scene_commit: 1 makes the instance a ground that records what
 * the rest of the scene does to the light on it, as Cycles 3.0 and later
 * do (docs/rendering.md, "Shadow catcher"). A camera sample whose first
 * surface is a catcher is traced twice with the same random numbers: once
 * in the whole scene (the catcher lit, shadowed and reflecting as it is),
 * once in the catchers alone (every other instance and its emission gone
 * for every ray); the ratio of the two, per channel, is
 * SUNLIT_PASS_SHADOW_CATCHER: 1 where nothing changes the light, below 1
 * in shadows, above in reflected light. The combined pass then holds what
 * sunlit_render_params.shadow_catcher_pass says. Every ray other than
 * camera rays reaching the catcher first sees it as a surface of the
 * scene. 0 (a new instance's): an ordinary surface. */
SUNLIT_API sunlit_status sunlit_scene_set_instance_shadow_catcher(sunlit_scene *scene,
                                                                  int instance_id,
                                                                  int shadow_catcher);

/* Light groups (Blender 3.2+: View Layer > Light Groups, and a lamp's,
 * an object's or the world's Light Group): each light source belongs to
 * one group of 0 .. SUNLIT_MAX_LIGHT_GROUPS - 1 or to none (-1, every new
 * source's), and a render of params.light_groups groups keeps, per group,
 * the light its sources bring to the camera (sunlit_render_read_light_
 * group): with every source in a group, the groups add up to the combined
 * pass. Taken at the next sunlit_scene_commit; a group out of range is
 * refused naming it. */
#define SUNLIT_MAX_LIGHT_GROUPS 32

/* The group of lamp `lamp_id` (a sun lamp's too). */
SUNLIT_API sunlit_status sunlit_scene_set_lamp_light_group(sunlit_scene *scene, int lamp_id,
                                                           int group);
/* The group of instance `instance_id`'s emission. */
SUNLIT_API sunlit_status sunlit_scene_set_instance_light_group(sunlit_scene *scene,
                                                               int instance_id, int group);
/* The environment's groups: `map_group` for its map (the background the
 * camera sees and the light of the lighting map), `sun_group` for its
 * parallel lights (the extracted sun), which Blender puts in the world's
 * group and an artist may want apart to grade the sun against the sky. */
SUNLIT_API sunlit_status sunlit_scene_set_environment_light_groups(sunlit_scene *scene,
                                                                   int map_group,
                                                                   int sun_group);

/* Append a material to the scene's list (retained) and return its index
 * in *index; triangles refer to it by that index. */
SUNLIT_API sunlit_status sunlit_scene_add_material(sunlit_scene *scene,
                                                   sunlit_material *material, int *index);
/* Replace the material at `index` (the old one is released). */
SUNLIT_API sunlit_status sunlit_scene_set_material(sunlit_scene *scene, int index,
                                                   sunlit_material *material);

/* The environment that lights the scene and that camera rays see where
 * they miss (retained; NULL = black, no parallel lights). */
SUNLIT_API sunlit_status sunlit_scene_set_environment(sunlit_scene *scene,
                                                      sunlit_environment *environment);

/* Blender's lamp kinds, as its render engine hands them over. */
typedef enum sunlit_lamp_type {
    /* A sphere of `radius` (0 = a point) emitting uniformly: Blender's
     * point lamp. */
    SUNLIT_LAMP_POINT = 0,
    /* A point lamp restricted to a cone about the lamp's -Z axis of
     * half-angle spot_size_deg / 2, with Blender's smoothstep blend. */
    SUNLIT_LAMP_SPOT = 1,
    /* A rectangle size_x x size_y in the lamp's XY plane, emitting
     * towards its -Z side (Blender's area lamp, shape rectangle / square). */
    SUNLIT_LAMP_AREA_RECTANGLE = 2,
    /* A disk (ellipse) of diameters size_x, size_y in the lamp's XY plane,
     * emitting towards -Z. */
    SUNLIT_LAMP_AREA_DISK = 3,
    /* A distant light from the lamp's +Z axis (it shines along -Z) with an
     * angular diameter angle_deg (0 = a delta): Blender's sun lamp. */
    SUNLIT_LAMP_SUN = 4
} sunlit_lamp_type;

typedef struct sunlit_lamp_params {
    size_t size;               /* set by sunlit_lamp_params_init */
    sunlit_lamp_type type;
    double lamp_to_world[16];  /* row-major 4x4 (Blender's matrix_world); rigid + uniform scale */
    /* Emission = color_rgb x power, with Blender's conventions (Cycles):
     * POINT and SPOT: radiant intensity power / (4 pi) per steradian (a
     * spot is a point lamp masked by its cone, not renormalised), spread
     * over the sphere of `radius` as uniform radiance; AREA: a one-sided
     * Lambertian emitter of radiance power / (4 x area) (Cycles' area.h:
     * Blender's area "power" is not the flux, which is pi/4 x power);
     * SUN: irradiance `power` at normal incidence, uniform radiance inside
     * its cone. Units: the environment's radiance units x m^2 x sr
     * (POINT, SPOT, AREA; "W" in Blender) and radiance units x sr (SUN).
     * Each color_rgb[k] x power is at most 1e30 (the integrator carries
     * radiance in float). */
    double color_rgb[3];
    double power;
    double radius;             /* POINT, SPOT: sphere radius (Blender's shadow_soft_size); 0 = point */
    double spot_size_deg;      /* SPOT: full cone angle, (0, 180] */
    double spot_blend;         /* SPOT: [0, 1] */
    double size_x, size_y;     /* AREA: extents in the lamp's X and Y, > 0 */
    double angle_deg;          /* SUN: angular diameter, [0, 180) */
    int visible_to_camera;     /* 1: camera rays see the lamp's surface (AREA, POINT with radius) */
} sunlit_lamp_params;

/* Defaults: POINT at the origin, white, power 0, radius 0, spot 45 deg,
 * blend 0.15, size 1 x 1, angle 0.526 deg (the sun's mean angular
 * diameter), visible_to_camera 0. */
SUNLIT_API void sunlit_lamp_params_init(sunlit_lamp_params *params);
SUNLIT_API sunlit_status sunlit_scene_add_lamp(sunlit_scene *scene,
                                               const sunlit_lamp_params *params, int *lamp_id);
SUNLIT_API sunlit_status sunlit_scene_set_lamp(sunlit_scene *scene, int lamp_id,
                                               const sunlit_lamp_params *params);
SUNLIT_API sunlit_status sunlit_scene_remove_lamp(sunlit_scene *scene, int lamp_id);

/* Build what changed since the last commit: Embree BVHs of added or
 * replaced meshes, the top level, the emissive-triangle and lamp
 * distributions. Checks every triangle's material index against the
 * material list (an error naming the mesh, and the triangle when the mesh
 * has per-triangle indices). Refused with SUNLIT_ERROR_BUSY while a render
 * of the scene runs (the staged changes are kept: commit again once it has
 * ended).
 * Runs on the device's threads. A scene that was never committed cannot be
 * rendered. */
SUNLIT_API sunlit_status sunlit_scene_commit(sunlit_scene *scene);

/* What a committed scene holds and what it costs (plain data; start with
 * sunlit_scene_info_init). */
typedef struct sunlit_scene_info {
    size_t size;                  /* set by sunlit_scene_info_init */
    int mesh_count;
    int instance_count;
    int material_count;
    int lamp_count;
    int64_t triangle_count;       /* over meshes (each once) */
    int64_t instanced_triangle_count; /* over instances */
    int64_t emissive_triangle_count;  /* over instances, for next-event estimation */
    /* Bytes the scene holds besides Embree's BVHs: mesh arrays
     * (positions, indices, per-vertex normals, material ids), per-corner
     * normals and UVs on their own, per-instance data, and the light
     * distributions. */
    size_t mesh_bytes;
    size_t corner_attribute_bytes;
    size_t instance_bytes;
    size_t light_bytes;
    /* Embree's own memory for the BVHs (its memory monitor). */
    size_t embree_bytes;
    double bounds_min[3], bounds_max[3]; /* world bounding box of the instances */
    int committed;                /* 1 when nothing changed since the last commit */
} sunlit_scene_info;

SUNLIT_API void sunlit_scene_info_init(sunlit_scene_info *info);
SUNLIT_API sunlit_status sunlit_scene_get_info(const sunlit_scene *scene, sunlit_scene_info *info);

/* ---- camera and render (module render) ----------------------------------- */

typedef enum sunlit_camera_type {
    SUNLIT_CAMERA_PERSPECTIVE = 0,
    SUNLIT_CAMERA_ORTHOGRAPHIC = 1
} sunlit_camera_type;

/* Blender's sensor fit. */
typedef enum sunlit_sensor_fit {
    SUNLIT_SENSOR_FIT_AUTO = 0,       /* sensor_width spans the larger image side */
    SUNLIT_SENSOR_FIT_HORIZONTAL = 1, /* sensor_width spans the width */
    SUNLIT_SENSOR_FIT_VERTICAL = 2    /* sensor_height spans the height */
} sunlit_sensor_fit;

/* A camera in Blender's convention: it looks down its local -Z with +Y up
 * (+X to the right); camera_to_world is the camera object's matrix_world
 * (row-major 4x4, rigid). */
typedef struct sunlit_camera_params {
    size_t size;                  /* set by sunlit_camera_params_init */
    sunlit_camera_type type;
    double camera_to_world[16];
    double focal_length_mm;       /* PERSPECTIVE, > 0 */
    double sensor_width_mm;       /* > 0 */
    double sensor_height_mm;      /* > 0 (SENSOR_FIT_VERTICAL) */
    sunlit_sensor_fit sensor_fit;
    double shift_x, shift_y;      /* in units of the larger side, as Blender's */
    double ortho_scale;           /* ORTHOGRAPHIC: the larger side's extent, scene units */
    double clip_start, clip_end;  /* scene units along the view direction, 0 <= start < end */
    /* Thin-lens depth of field: the aperture's f-number (0 = a pinhole,
     * no defocus) and the distance in focus (scene units, > 0). The lens
     * radius is focal_length / (2 f-number) (Blender's aperture_fstop). */
    double aperture_fstop;
    double focus_distance;
} sunlit_camera_params;

/* Every camera ray must start and point where Embree takes rays (each
 * coordinate within 1e18): sunlit_render_create refuses, naming the
 * fields, a camera position, an orthographic plane (ortho_scale, shift),
 * a lens radius, a focus distance or a clip_start past 1e18 scene units,
 * and a perspective view plane (sensor / focal length, shift) reaching past
 * 1e6 at unit distance (a field of view of about 180 deg). */
/* Defaults: PERSPECTIVE at the origin looking down -Z, 50 mm on a 36 x 24
 * mm sensor, AUTO fit, no shift, ortho_scale 6, clip 0.1 .. 1000, no
 * depth of field (fstop 0, focus 10). */
SUNLIT_API void sunlit_camera_params_init(sunlit_camera_params *params);

typedef struct sunlit_render sunlit_render;

/* Where a render's random numbers come from (docs/rendering.md, "Sampler").
 * INDEPENDENT: independent uniform numbers per (pixel, sample, seed)
 * (PCG32), whose sample variance is an honest estimate of the error. SOBOL:
 * an Owen-scrambled Sobol sequence, padded in pairs of dimensions (Burley,
 * "Practical Hash-based Owen Scrambling", JCGT 2020), as two independently
 * scrambled replicates interleaved (even and odd samples): the error falls
 * faster with the samples, and the spread of the two replicates' means
 * gives the progress's error estimate. The variance pass and
 * noise_threshold use the samples' variance with either sampler, which
 * with SOBOL overstates the error (conservative: pixels stop later than
 * they could, never earlier). Both are deterministic per (pixel of the
 * full image, sample, seed). The values are pinned. */
typedef enum sunlit_sampler {
    SUNLIT_SAMPLER_INDEPENDENT = 0,
    SUNLIT_SAMPLER_SOBOL = 1
} sunlit_sampler;

typedef struct sunlit_render_params {
    size_t size;                  /* set by sunlit_render_params_init */
    int width, height;            /* the full image, pixels, 1 .. 65536 each */
    /* The sub-rectangle rendered (border render), in pixels of the full
     * image, top-left origin; width or height 0 = the whole image. Its
     * pixels are bit for bit those of the full render. */
    int border_x, border_y, border_width, border_height;
    int samples;                  /* samples per pixel, >= 1 (the most, with noise_threshold) */
    /* Adaptive stop (0 = off): a pixel stops when its estimated standard
     * error / max(its value, noise_floor) falls below it, checked after
     * every pass from min_samples on. noise_floor is 1e-3 x the image's
     * mean luminance after the first pass (noise_reference > 0 gives it
     * instead: a farm passes the same to every tile so their pixels stop
     * alike). */
    double noise_threshold;
    double noise_reference;
    int min_samples;              /* >= 1; the adaptive stop's first check */
    double time_limit_s;          /* wall time, 0 = none: stops after the pass that passes it */
    int max_bounces;              /* 0 = direct light only, ..1024 */
    int rr_start_bounce;          /* Russian roulette from this bounce on */
    int tile_size;                /* pixels per tile side (scheduling only), 8..1024 */
    uint64_t seed;
    /* The pixel filter's width in pixels (Blackman-Harris, importance
     * sampled, as Cycles: each sample counts only in its own pixel, which
     * keeps pixels independent); 0.01 samples pixel centres only. */
    double filter_width_px;
    int samples_per_pass;         /* samples each pixel gets per pass, >= 1 */
    sunlit_sampler sampler;
    /* Appended in 0.3. 1: a transparent film (Blender's Film >
     * Transparent): what camera rays see of the environment directly,
     * through cut-out holes too, is left out of the combined pass, which
     * is then transparent black where alpha is 0 and premultiplied by
     * alpha at the edges. The environment still lights the scene and is
     * seen in reflections and through glass, as in Cycles without its
     * Transparent Glass option; lamps seen directly still add their light.
     * 0 (default): the background in colour. */
    int film_transparent;
    /* Appended in 0.3. With a shadow catcher in the scene (sunlit_scene_
     * set_instance_shadow_catcher), what the combined pass holds, as
     * Cycles' View Layer > Passes > Shadow Catcher:
     *   0 (default; the pass off): the approximate shadow catcher. With
     *     film_transparent the catcher is black with alpha = the shadow's
     *     density, 1 - the mean of SUNLIT_PASS_SHADOW_CATCHER's channels
     *     (clamped to 0..1): an alpha-over onto the backplate darkens it
     *     in grey; without it the catcher shows the background behind it
     *     times that mean, alpha 1.
     *   1 (the pass on): the matte alone, the scene without the catcher
     *     (the catcher transparent black); the composite is
     *     backplate x SUNLIT_PASS_SHADOW_CATCHER, then the combined pass
     *     over it, which keeps coloured shadows and reflected light.
     * Without a catcher it changes nothing. */
    int shadow_catcher_pass;
    /* Appended in 0.3. 1: the film also keeps the data passes of each
     * pixel's first sample (SUNLIT_PASS_DEPTH, _INSTANCE_ID,
     * _MATERIAL_INDEX: 36 bytes a pixel more); 0 (default): it does not,
     * and reading them fails naming this field. */
    int data_passes;
    /* Appended in 0.3. The light groups the film keeps (0 = none, the
     * default; at most SUNLIT_MAX_LIGHT_GROUPS): groups 0 .. light_groups - 1
     * of the scene's sources (sunlit_scene_set_lamp_light_group), 12 bytes a
     * pixel each, read with sunlit_render_read_light_group; light of a
     * source in a higher group is in the combined pass only. */
    int light_groups;
    /* Appended in 0.3. 1: the film also keeps the light passes, Cycles'
     * Diffuse / Glossy / Transmission Direct, Indirect and Color, Emission
     * and Environment (SUNLIT_PASS_DIFFUSE_DIRECT .. _ENVIRONMENT: 396
     * bytes a pixel more); 0 (default): it does not, and reading them fails
     * naming this field. */
    int light_passes;
    /* Appended in 0.3. Cryptomatte's coverage (Friedman, Jones 2015,
     * "Fully Automatic ID Mattes with Support for Motion Blur and
     * Transparency"; read with sunlit_render_read_cryptomatte): the ranks
     * kept per pixel for each kind of id, 0 (default) none, at most
     * SUNLIT_MAX_CRYPTOMATTE_RANKS; 16 bytes a pixel a rank. */
    int cryptomatte_ranks;
    /* Appended in 0.3. With film_transparent, Cycles' Transparent Glass
     * (Film > Transparent > Transparent Glass): 1 lets camera rays that
     * only passed through glass, each crossing a transmission of GGX alpha
     * at most transparent_glass_roughness (a dielectric's refraction or
     * thin glass), leave the background out as well: what they carry of
     * it is taken from alpha instead of added to the colour; 0 (default):
     * the background seen through glass is in the colour, alpha 1. */
    int transparent_glass;
    double transparent_glass_roughness; /* GGX alpha, [0, 1]; default 0.1 (Cycles') */
    /* Appended in 0.3. 1: the film also keeps the mist pass
     * (SUNLIT_PASS_MIST, 12 bytes a pixel), Cycles' Mist: per sample, the
     * first surface's distance from the camera (perspective: from its
     * position; orthographic: along its view axis), d, as
     * m = clamp((d - mist_start) / mist_depth, 0, 1) ^ mist_exponent, and
     * 1 where the camera ray meets no surface; the pass is the samples'
     * mean. mist_start >= 0, mist_depth > 0 (scene units), mist_exponent
     * > 0 (Blender's falloff: Quadratic 2, Linear 1, Inverse Quadratic
     * 0.5). Defaults: off, 5, 25, 2 (Blender's world defaults). */
    int mist;
    double mist_start, mist_depth, mist_exponent;
    /* Appended in 0.3. 1: the film also keeps the UV pass (SUNLIT_PASS_UV,
     * 36 bytes a pixel), Cycles' UV: per sample, the first surface's UVs
     * (its mesh's sunlit_mesh_params uvs: Blender's render UV map) and 1,
     * or 0, 0, 0 where its mesh has none or nothing is hit; the samples'
     * mean. */
    int uv_pass;
    /* Appended in 0.3. 1: the film also keeps the ambient occlusion pass
     * (SUNLIT_PASS_AO, 28 bytes a pixel), Cycles' AO: per sample, at the
     * first surface, one cosine-distributed ray about its shading normal
     * (on the viewer's side) that nothing blocks within ao_distance (scene
     * units, > 0; Blender's World > Ambient Occlusion > Distance, default
     * 10) counts 1, a blocked one 0, and a sample that meets no surface 0;
     * the samples' mean, grey. Its ray draws numbers of its own: the other
     * passes are bit for bit those without it. */
    int ao_pass;
    double ao_distance;
    /* Appended in 0.3. 1: the film also keeps the normal pass
     * (SUNLIT_PASS_SURFACE_NORMAL, 36 bytes a pixel), Cycles' Normal: per
     * sample the first surface's shading normal (world frame, turned to
     * the viewer; 0 where nothing is hit), the samples' mean. Unlike
     * SUNLIT_PASS_NORMAL (the denoiser's), it stops at the first surface,
     * a mirror or clear glass included. */
    int normal_pass;
    /* Appended in 0.3: Cycles' Light Paths > Clamping and Caustics, in
     * Cycles' meanings (Blender manual, render/cycles/render_settings/
     * light_paths). Each trades a bias for less noise; the library's
     * defaults (0, 0, 0, 1, 1) keep the estimate unbiased, where Cycles'
     * own defaults are 0, 10, 1, 1, 1 (the add-on passes the scene's).
     *   clamp_direct, clamp_indirect: the largest light one contribution
     * (a light sample, an emitter or the background met by a ray, with its
     * path's throughput and MIS weight) may bring, as the mean of its
     * three channels: one whose |R| + |G| + |B| exceeds 3 x the limit is
     * scaled down to it (Cycles' film_clamp_light, 3 x the setting). Direct
     * is what the camera sees and the light reaching the first surface;
     * indirect the rest. In the environment's radiance units; 0 = no
     * clamp; >= 0 and finite.
     *   filter_glossy: Cycles' Filter Glossy (blur_glossy). At a surface
     * the path reaches after rough bounces, with p the smallest density
     * (per steradian) those bounces drew their rays with, p < filter_glossy
     * raises every GGX lobe's alpha (conductor, glass, coat) to at least
     * 0.5 sqrt(1 - p / filter_glossy): a glossy lobe seen through a diffuse
     * bounce turns rough enough for next-event estimation to find a small
     * light (the sun off a smooth coat). Delta bounces and cut-outs leave p
     * as it was, and the camera's first surface is never blurred. 0 = off;
     * >= 0 and finite.
     *   caustics_reflective, caustics_refractive: 0 leaves out, at a
     * surface reached by a ray a diffuse lobe drew, its glossy
     * (reflective) or its transmission (refractive) lobes: they take no
     * light sample and end the path if drawn. 1 (default) keeps them. */
    double clamp_direct;
    double clamp_indirect;
    double filter_glossy;
    int caustics_reflective;
    int caustics_refractive;
    /* Appended in 0.3. How a light sample picks one of the local emitters
     * (point, spot and area lamps, emissive triangles): 1 (default) by a
     * light tree, a hierarchy of their bounds, directions and power that
     * weighs each by what it can give the shading point (Conty Estevez and
     * Kulla, HPG 2018; Cycles 3.5+'s Light Tree, on by default there too),
     * so the near lamps of a studio with hundreds get the samples; 0 in
     * proportion to power alone, wherever the point. Both are unbiased;
     * the tree costs a walk of its depth (about log2 of the emitter count)
     * per light sample and per lamp or emitter a ray hits. */
    int light_tree;
} sunlit_render_params;

/* Defaults: 640 x 360, whole image, 64 samples, noise threshold 0
 * (reference 0, min samples 16), no time limit, 8 bounces, Russian
 * roulette from bounce 3, 32-pixel tiles, seed 0, filter 1.5 px, 1 sample
 * per pass, the Sobol sampler, an opaque film, the light tree. */
SUNLIT_API void sunlit_render_params_init(sunlit_render_params *params);

/* A render of `scene` (committed) through `camera`: allocates the film
 * for the sub-rectangle and validates everything (a message naming the
 * field), but traces nothing until sunlit_render_start. The scene and its
 * device must outlive the render and not change while it runs. */
SUNLIT_API sunlit_status sunlit_render_create(sunlit_scene *scene,
                                              const sunlit_camera_params *camera,
                                              const sunlit_render_params *params,
                                              sunlit_render **out);
/* Cancel (if running), wait and free. NULL is a no-op. */
SUNLIT_API void sunlit_render_destroy(sunlit_render *render);

/* Start rendering on a thread of its own, which runs passes on the
 * device's pool, and return at once. A render starts once. */
SUNLIT_API sunlit_status sunlit_render_start(sunlit_render *render);
/* Ask a running render to stop; returns at once (wait for it to end).
 * Any thread; a render not running is a no-op. */
SUNLIT_API sunlit_status sunlit_render_cancel(sunlit_render *render);
/* Block until the render ends and return its status: SUNLIT_OK when it
 * finished, SUNLIT_ERROR_CANCELLED when it was cancelled (its film keeps
 * the passes completed), the worker's error otherwise (also recorded on
 * the device). A render never started returns SUNLIT_ERROR_INVALID_ARGUMENT.
 * Poll sunlit_render_get_progress to wait with a timeout; waiting twice
 * returns the same status. */
SUNLIT_API sunlit_status sunlit_render_wait(sunlit_render *render);
/* start + wait: a render in the caller's thread's time. */
SUNLIT_API sunlit_status sunlit_render_run(sunlit_render *render);

typedef enum sunlit_render_state {
    SUNLIT_RENDER_CREATED = 0,
    SUNLIT_RENDER_RUNNING = 1,
    SUNLIT_RENDER_FINISHED = 2,
    SUNLIT_RENDER_CANCELLED = 3,
    SUNLIT_RENDER_FAILED = 4
} sunlit_render_state;

/* Progress, readable at any time from any thread (plain data; start with
 * sunlit_render_progress_init). */
typedef struct sunlit_render_progress {
    size_t size;                  /* set by sunlit_render_progress_init */
    sunlit_render_state state;
    int passes_done;              /* passes whose every pixel is on the film */
    int samples_done;             /* samples of the pixels still sampling, after passes_done */
    double fraction_done;         /* 0..1: samples taken over the most to take */
    double elapsed_s;
    /* The film's estimated error after passes_done: per-pixel standard
     * error / max(value, noise floor), pooled over each pixel's 5 x 5
     * neighbourhood, mean and 95th percentile over the rendered pixels
     * (-1 until every pixel has 2 samples). From the samples' variance
     * with INDEPENDENT, from the two replicates with SOBOL: within 1.5x of
     * the measured error with either (docs/rendering.md, "The error
     * estimate"). */
    double relative_error_mean;
    double relative_error_p95;
    int64_t pixels_converged;     /* stopped by the noise threshold */
    int64_t pixels;               /* in the sub-rectangle */
} sunlit_render_progress;

SUNLIT_API void sunlit_render_progress_init(sunlit_render_progress *progress);
SUNLIT_API sunlit_status sunlit_render_get_progress(const sunlit_render *render,
                                                    sunlit_render_progress *progress);

/* The film's passes. Every value is finite: a mean or a variance past
 * FLT_MAX (a variance does from sample values of 1.8e19 on) reads as
 * FLT_MAX, "at least this much". */
typedef enum sunlit_pass {
    /* Linear RGB radiance in the environment's units (nits when the map
     * is calibrated), and alpha (4 channels), as Cycles': with
     * film_transparent the fraction of samples whose camera ray hit
     * geometry that is not held out; on an opaque film 1 less the share
     * held out (sunlit_scene_set_instance_holdout, SUNLIT_MATERIAL_HOLDOUT),
     * so 1 wherever nothing is. */
    SUNLIT_PASS_COMBINED = 0,
    /* The first non-delta surface's albedo (denoising albedo), 3 channels. */
    SUNLIT_PASS_ALBEDO = 1,
    /* Its shading normal, world frame, 3 channels. */
    SUNLIT_PASS_NORMAL = 2,
    /* The variance of the combined pass's mean per channel (its squared
     * standard error) from the samples' variance, s^2 / n, 3 channels:
     * unbiased with the independent sampler, an overstatement with Sobol
     * (see sunlit_sampler). */
    SUNLIT_PASS_VARIANCE = 3,
    /* Samples taken per pixel, 1 channel. */
    SUNLIT_PASS_SAMPLE_COUNT = 4,
    /* The shadow catcher's light ratio, 3 channels (Cycles' Shadow Catcher
     * pass): per channel, the catchers' light with the scene divided by
     * their light alone, over the samples whose first surface was a
     * catcher, alpha-overed onto 1 by the combined alpha; 1 where no
     * sample reached a catcher and where the catchers alone are black.
     * Multiply the backplate by it. */
    SUNLIT_PASS_SHADOW_CATCHER = 5,
    /* The matte (Cycles' Shadow Catcher Matte without its approximation),
     * 4 channels: the scene without its catchers, which are transparent
     * black in it (alpha = the share of samples that did not reach a
     * catcher first; with film_transparent, that hit anything else);
     * the combined pass with shadow_catcher_pass 1, and without a catcher. */
    SUNLIT_PASS_SHADOW_CATCHER_MATTE = 6,
    /* The data passes (params.data_passes 1), 1 channel each, of the pixel's
     * first sample (index 0), as Cycles writes its Z and index passes: the
     * first surface the camera ray scatters on (past cut-out holes and the
     * instances the camera does not see):
     * DEPTH: its distance along the camera's view axis, scene units
     *   (Cycles' Z; 1e10 where the ray escapes or meets a held-out
     *   instance);
     * INSTANCE_ID: its instance id (-1 there);
     * MATERIAL_INDEX: its material's index in the scene's list (-1 there). */
    SUNLIT_PASS_DEPTH = 7,
    SUNLIT_PASS_INSTANCE_ID = 8,
    SUNLIT_PASS_MATERIAL_INDEX = 9,
    /* The light passes (params.light_passes 1), RGB, as Cycles defines them
     * (Blender manual, render/layers/passes, "Lighting Passes"). The light
     * of a sample is booked by the kind of lobe (diffuse, glossy,
     * transmission) at the camera path's first scattering: the part of its
     * next-event estimate each kind gives, and, for the light found past
     * it, the kind that drew the path on. DIRECT: light after that one
     * scattering; INDIRECT: after more; both divided by the kind's COLOR,
     * the mean albedo of its lobes at the first surface (0 where that is
     * 0). EMISSION: what the camera sees emitted (surfaces, lamps);
     * ENVIRONMENT: the environment the camera sees, also with
     * film_transparent, where the combined pass leaves it out. Without a
     * shadow catcher the combined pass's colour is, per pixel,
     *   sum over the kinds of (DIRECT + INDIRECT) x COLOR
     *   + EMISSION + ENVIRONMENT (not with film_transparent),
     * to float rounding; with one, the passes hold the scene's light with
     * the catchers as ordinary surfaces. */
    SUNLIT_PASS_DIFFUSE_DIRECT = 10,
    SUNLIT_PASS_DIFFUSE_INDIRECT = 11,
    SUNLIT_PASS_DIFFUSE_COLOR = 12,
    SUNLIT_PASS_GLOSSY_DIRECT = 13,
    SUNLIT_PASS_GLOSSY_INDIRECT = 14,
    SUNLIT_PASS_GLOSSY_COLOR = 15,
    SUNLIT_PASS_TRANSMISSION_DIRECT = 16,
    SUNLIT_PASS_TRANSMISSION_INDIRECT = 17,
    SUNLIT_PASS_TRANSMISSION_COLOR = 18,
    SUNLIT_PASS_EMISSION = 19,
    SUNLIT_PASS_ENVIRONMENT = 20,
    /* The mist (params.mist), 1 channel, 0 near .. 1 far and where nothing
     * is hit. */
    SUNLIT_PASS_MIST = 21,
    /* The UVs (params.uv_pass), 3 channels: U, V and the share of samples
     * that met a surface with UVs. */
    SUNLIT_PASS_UV = 22,
    /* Ambient occlusion (params.ao_pass), 3 channels (grey). */
    SUNLIT_PASS_AO = 23,
    /* The first surface's normal (params.normal_pass), 3 channels. */
    SUNLIT_PASS_SURFACE_NORMAL = 24
} sunlit_pass;

/* The most ranks of Cryptomatte coverage a render keeps per pixel and kind
 * of id. */
#define SUNLIT_MAX_CRYPTOMATTE_RANKS 16

/* The ids that Cryptomatte coverage is kept for: the first surface's
 * instance and its material's index in the scene's list. An object's
 * Cryptomatte is its instances' coverage, an asset's its objects' (the
 * caller merges ids that share a name). The values are pinned. */
typedef enum sunlit_id_kind {
    SUNLIT_ID_INSTANCE = 0,
    SUNLIT_ID_MATERIAL = 1
} sunlit_id_kind;

/* Cryptomatte coverage of the ids of `kind` (params.cryptomatte_ranks R):
 * per pixel of the sub-rectangle, R ids and R coverages into the caller's
 * arrays of pixels x R (row-major, bottom row first when flip_vertical),
 * ranked by coverage, the largest first: the share of the pixel's samples
 * whose first surface the camera ray scatters on (past cut-out holes and
 * the instances the camera does not see; not a held-out one) was that
 * id's. The ranks past the ids the pixel met are (-1, 0); where a pixel
 * met more than R ids, the samples of those it met after its first R are
 * left out (Cycles' slots drop them alike). Read once the render has
 * ended (refused while it runs, naming the state): the coverage is of
 * every sample taken. */
SUNLIT_API sunlit_status sunlit_render_read_cryptomatte(const sunlit_render *render,
                                                        sunlit_id_kind kind, int32_t *ids,
                                                        float *coverage, int flip_vertical);

/* Light group `group`'s pass (params.light_groups; RGB, the combined
 * pass's units and premultiplication), as sunlit_render_read_pass reads a
 * pass of 3 channels. A group the render does not keep is refused naming
 * it. */
SUNLIT_API sunlit_status sunlit_render_read_light_group(const sunlit_render *render, int group,
                                                        float *buffer, int channels,
                                                        size_t row_stride_bytes,
                                                        int flip_vertical);

/* Copy a pass of the sub-rectangle into a caller buffer of `channels`
 * floats per pixel (1..4: fewer than the pass has drops the last ones,
 * more pads with 0, and alpha with 1), rows `row_stride_bytes` apart (0 =
 * packed), bottom row first when flip_vertical (Blender's order). Consistent
 * at pass granularity: while the render runs it reads the last completed
 * pass. Thread-safe against the running render. */
SUNLIT_API sunlit_status sunlit_render_read_pass(const sunlit_render *render, sunlit_pass pass,
                                                 float *buffer, int channels,
                                                 size_t row_stride_bytes, int flip_vertical);
/* Write a pass as an OpenEXR (float, its channels) of the sub-rectangle,
 * atomically (a temporary file renamed). */
SUNLIT_API sunlit_status sunlit_render_write_exr(const sunlit_render *render, sunlit_pass pass,
                                                 const char *path);

#define SUNLIT_RENDER_MAX_DEPTHS 33 /* bounce depths reported: 0..31, then 32 and more */

/* Where the image's energy came from (plain data; start with
 * sunlit_render_stats_init). "Energy" is the sum over the film of the
 * luminance the samples carried. */
typedef struct sunlit_render_stats {
    size_t size;                  /* set by sunlit_render_stats_init */
    /* By the bounce at which light was picked up: [0] what camera rays
     * see directly (emitters, the background), [1] direct light on the
     * first surface, [k] light after k - 1 further scatterings. */
    double energy_by_depth[SUNLIT_RENDER_MAX_DEPTHS];
    /* By source kind. */
    double energy_background;     /* camera rays (and delta paths) that see the panorama */
    double energy_environment;    /* the panorama lighting surfaces */
    double energy_parallel;       /* parallel lights: the environment's and sun lamps */
    double energy_lamps;          /* point, spot and area lamps */
    double energy_emission;       /* emissive triangles */
    double energy_total;
    /* The smallest max_bounces that keeps 99.5% of the energy this render
     * saw (meaningful when it ran with a larger max_bounces). */
    int recommended_max_bounces;
    int64_t camera_rays, intersection_rays, occlusion_rays;
    double elapsed_s;
    double rays_per_second;       /* (intersection + occlusion) / elapsed */
    size_t film_bytes;
    /* Light terms the integrator left out because they were not finite in
     * its float arithmetic (past FLT_MAX = 3.4e38, or NaN): a lamp of
     * power 1e30 seen from 1e-5 scene units, a map pixel near FLT_MAX
     * times a large strength. Each term is one light reached by one
     * strategy at one path vertex; a path whose finite terms sum past
     * FLT_MAX loses all of them. Such light renders black, not saturated,
     * so a render with a count above 0 is darker than its scene: scale the
     * emitters or the strength down. Also counted, one each: paths ended
     * by a ray Embree cannot take (a coordinate past 1.844e18; the scene
     * and camera limits keep every ray inside it, so this is a last guard).
     * 0 for every scene within the ordinary ranges. Of the complete passes, like the energies, so the
     * same for any thread count. */
    int64_t dropped_contributions;
} sunlit_render_stats;

SUNLIT_API void sunlit_render_stats_init(sunlit_render_stats *stats);
SUNLIT_API sunlit_status sunlit_render_get_stats(const sunlit_render *render,
                                                 sunlit_render_stats *stats);

#ifdef __cplusplus
}
#endif

#endif /* SUNLIT_RENDER_H */
