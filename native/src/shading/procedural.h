/*
 * procedural.h — Blender's procedural textures, computed as Cycles computes
 * them (internal). A texture here gives, for the same input point and
 * parameters, the float32 value a Cycles render of the same node gives, so
 * that a material translated from Blender looks the same in Sunlit.
 *
 * The reference is Cycles' SVM kernel (intern/cycles/kernel/svm/ in
 * Blender's sources): noise.h (Perlin noise), fractal_noise.h (fBM),
 * noisetex.h (Noise Texture), voronoi.h, wave.h, brick.h and musgrave.h,
 * with the hashes of intern/cycles/util/hash.h. Each function cites the one
 * it follows; tests/c/test_procedural.c compares them with values rendered
 * by Blender 3.4 and 5.0 (tests/data/procedural_reference.tsv).
 *
 * The point p is the texture's Vector input (what the node's Vector socket
 * receives, before the node's Scale). Everything is float, as in Cycles,
 * and pure: no state, thread-safe. Output pointers may be NULL when that
 * output is not wanted (as Cycles skips an unlinked socket's work).
 *
 * Where Blender versions differ, the functions follow the newest Cycles
 * where it agrees with the older ones inside the sockets' ranges, and say
 * what differs otherwise (the Voronoi hash of Blender 5.0 has its own
 * function).
 */
#ifndef SUNLIT_SHADING_PROCEDURAL_H
#define SUNLIT_SHADING_PROCEDURAL_H

#include <stdint.h>

/* Voronoi distance metrics (Cycles NodeVoronoiDistanceMetric, the order of
 * Blender's enum). */
enum {
    SUNLIT__VORONOI_EUCLIDEAN = 0,
    SUNLIT__VORONOI_MANHATTAN = 1,
    SUNLIT__VORONOI_CHEBYCHEV = 2,
    SUNLIT__VORONOI_MINKOWSKI = 3
};

/* Wave Texture settings (Cycles NodeWaveType, NodeWaveBandsDirection,
 * NodeWaveRingsDirection, NodeWaveProfile: the order of Blender's enums). */
enum { SUNLIT__WAVE_BANDS = 0, SUNLIT__WAVE_RINGS = 1 };
enum {
    SUNLIT__WAVE_DIRECTION_X = 0,
    SUNLIT__WAVE_DIRECTION_Y = 1,
    SUNLIT__WAVE_DIRECTION_Z = 2,
    SUNLIT__WAVE_DIRECTION_DIAGONAL = 3, /* bands */
    SUNLIT__WAVE_DIRECTION_SPHERICAL = 3 /* rings */
};
enum { SUNLIT__WAVE_SINE = 0, SUNLIT__WAVE_SAW = 1, SUNLIT__WAVE_TRIANGLE = 2 };

/* Musgrave types in this library's numbering. Note that it is not
 * Blender's: Blender's DNA (SHD_MUSGRAVE_*) and Cycles' NodeMusgraveType
 * order them multifractal 0, fBM 1, hybrid 2, ridged 3, hetero terrain 4,
 * so a translator maps the node's musgrave_type name, not its number. */
enum {
    SUNLIT__MUSGRAVE_FBM = 0,
    SUNLIT__MUSGRAVE_MULTIFRACTAL = 1,
    SUNLIT__MUSGRAVE_RIDGED_MULTIFRACTAL = 2,
    SUNLIT__MUSGRAVE_HYBRID_MULTIFRACTAL = 3,
    SUNLIT__MUSGRAVE_HETERO_TERRAIN = 4
};

/* Noise Texture, 3D, fBM type (noisetex.h, svm_node_tex_noise and
 * noise_texture_3d; fractal_noise.h, noise_fbm). Lacunarity and Normalize
 * came with Blender 4.0; 2 and on (normalize != 0) give the earlier node's
 * output. detail is clamped to [0, 15] and roughness to >= 0 as in Blender
 * 4.0+; Blender 3.x also clamps roughness to <= 1 (the socket's range).
 * *fac in [0, 1] when normalized (signed, about [-1, 1] times the octaves'
 * amplitude sum, when not); color = (fac, two more fBMs at offset points).
 * For |p * scale| beyond 1e5 Blender 4.2+ repeats the noise every 1e5
 * (fix of issue 119797), which this follows; Blender 3.x and 4.0-4.1 do
 * not. */
void sunlit__noise_texture(const float p[3], float scale, float detail, float roughness,
                           float lacunarity, float distortion, int normalize, float *fac,
                           float color[3]);

/* Voronoi Texture, 3D, feature F1, detail 0 (voronoi.h, voronoi_f1_3d and
 * svm_node_tex_voronoi): the distance to the nearest feature point, that
 * cell's colour and the point's position (divided by scale, as the node
 * outputs it). metric: SUNLIT__VORONOI_*; exponent is Minkowski's. As in
 * Blender 2.81-4.5, whose cell hash is Jenkins' lookup3 of the cell's
 * float coordinates. randomness is clamped to [0, 1]. */
void sunlit__voronoi_f1(const float p[3], float scale, float randomness, float exponent,
                        int metric, float *distance, float color[3], float position[3]);

/* The same for Blender 5.0+, whose cell hash is PCG 3D of the integer cell
 * (the "speedup Voronoi by changing the hash function" change): the same
 * kind of pattern, other cells' points and colours. */
void sunlit__voronoi_f1_blender5(const float p[3], float scale, float randomness,
                                 float exponent, int metric, float *distance, float color[3],
                                 float position[3]);

/* Wave Texture (wave.h, svm_wave and svm_node_tex_wave). type
 * SUNLIT__WAVE_BANDS / RINGS; direction SUNLIT__WAVE_DIRECTION_* (X, Y, Z,
 * then diagonal for bands, spherical for rings); profile SUNLIT__WAVE_SINE
 * / SAW / TRIANGLE. The distortion noise is 3D fBM of p * scale *
 * detail_scale with detail clamped to [0, 15] and detail_roughness to
 * [0, 1], as Blender 3.x clamps them (Blender 4.0+ does not clamp, which
 * differs only for linked values beyond the sockets' ranges). Returns fac
 * in [0, 1]; the node's Color is (fac, fac, fac). */
float sunlit__wave_texture(const float p[3], int type, int direction, int profile, float scale,
                           float distortion, float detail, float detail_scale,
                           float detail_roughness, float phase);

/* Brick Texture (brick.h, svm_brick and svm_node_tex_brick): the node's
 * Color output in color_out and its Fac (the mortar's weight, 1 in the
 * mortar) in *fac. offset, offset_frequency, squash and squash_frequency are
 * the node's properties (not sockets); a frequency of 0 turns both offset
 * and squash off, as in Cycles. */
void sunlit__brick_texture(const float p[3], const float color1[3], const float color2[3],
                           const float mortar[3], float scale, float mortar_size,
                           float mortar_smooth, float bias, float brick_width, float row_height,
                           float offset, int offset_frequency, float squash,
                           int squash_frequency, float color_out[3], float *fac);

/* Musgrave Texture, 3D (musgrave.h, svm_node_tex_musgrave and
 * noise_musgrave_*_3d), of Blender up to 4.0; 4.1 replaced the node by the
 * Noise Texture's types (its versioning converts the parameters). type:
 * SUNLIT__MUSGRAVE_* (this library's numbering, see above). dimension and
 * lacunarity are clamped to >= 1e-5 and detail to [0, 15] as in Cycles.
 * Returns the node's Fac (unbounded). */
float sunlit__musgrave_texture(const float p[3], int type, float scale, float detail,
                               float dimension, float lacunarity, float offset, float gain);

#endif
