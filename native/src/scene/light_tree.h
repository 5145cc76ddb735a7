/*
 * light_tree.h — a bounding volume hierarchy over the local emitters
 * (lamps and emissive triangles) that picks one for next-event estimation
 * by its importance at the shading point, and finds the lamps a ray meets.
 * Internal to the scene module (lights.c builds it at commit).
 *
 * Each node bounds its emitters' positions (a box), the directions they
 * emit in (a cone of half-angle theta_o about an axis, plus theta_e, the
 * spread about any of those directions) and their power. At a point p the
 * importance of a node is an upper bound of what its emitters can give p:
 *
 *   I = power x cos(theta') / d^2,  theta' = max(0, theta_w - theta_o - theta_b)
 *
 * with d the distance from p to the box's centre (at least half its
 * diagonal), theta_w the angle between the axis and the direction from the
 * centre to p, theta_b the half-angle the box's bounding sphere subtends at
 * p; I = 0 when theta' >= theta_e (p sees only the emitters' backs).
 * Given the receiver's normal n, I is multiplied by cos(max(0, theta_i -
 * theta_b)), theta_i the angle between the direction to the centre and
 * the line of n (|cos|: two-sided, so a surface that transmits loses
 * nothing), the bound of the cosine at the receiver.
 * Sampling walks from the root, choosing a child in proportion to its
 * importance; the probability of an emitter is the product of the choices
 * on its path. This is the light tree of Conty Estevez and Kulla, "Importance
 * Sampling of Many Lights with Adaptive Tree Splitting" (HPG 2018), in the
 * form of pbrt-v4's BVHLightSampler (lightsamplers.h: LightBounds::Importance
 * and the SAOH build). The integrator asks with the vertex's point and
 * geometric normal both for a light sample and for the density MIS asks
 * for afterwards, so both are the same function of the same inputs.
 *
 * Emitters of zero power are not in the tree (probability 0, as the
 * power distribution gives them). One float number walks the tree, so a
 * second child whose share at a node is under 2^-24 (its importance that
 * far below its sibling's) is never drawn: its probability is then 0 for
 * the sampler and for the MIS side alike (1 - the first child's, which
 * rounds to 1).
 */
#ifndef SUNLIT_LIGHT_TREE_H
#define SUNLIT_LIGHT_TREE_H

#include "../core/core.h"

#include <stdint.h>

/* One emitter as the tree sees it (world frame). */
typedef struct sunlit__light_bounds {
    float lo[3], hi[3];  /* the box of every point that emits */
    float axis[3];       /* unit: the cone's axis (any for an omnidirectional emitter) */
    float cos_theta_o;   /* cosine of the cone's half-angle (-1: every direction) */
    float cos_theta_e;   /* cosine of the spread about the cone's directions */
    float power;         /* the flux's luminance, > 0 to be in the tree */
    int hittable;        /* 1: a ray can hit it (a lamp with a surface) */
} sunlit__light_bounds;

typedef struct sunlit__light_tree_node {
    float lo[3], hi[3];
    float axis[3];
    float cos_theta_o, cos_theta_e;
    float power;
    /* An interior node's first child is the next node, its second this
     * index; a leaf holds emitter `-1 - child`. */
    int32_t child;
    int32_t hittable;   /* the subtree holds a hittable emitter */
} sunlit__light_tree_node;

typedef struct sunlit__light_tree {
    int node_count;
    sunlit__light_tree_node *nodes;
    int light_count;
    /* Per emitter: its path from the root, bit k set where it takes the
     * second child at depth k, and its depth (SUNLIT__LIGHT_TREE_ABSENT:
     * not in the tree). */
    uint64_t *trail;
    uint8_t *depth;
} sunlit__light_tree;

#define SUNLIT__LIGHT_TREE_ABSENT 255u

/* Builds the tree over `count` emitters (indices 0 .. count - 1 as given).
 * An empty tree (no emitter with power) is valid: it samples nothing. */
sunlit_status sunlit__light_tree_build(sunlit__light_tree *tree,
                                       const sunlit__light_bounds *lights, int count);
void sunlit__light_tree_free(sunlit__light_tree *tree);

/* One emitter for a light sample at p with normal n (unit; NULL: none,
 * a point in space), u in [0, 1): 1 with *light and its probability *pmf
 * (> 0), 0 when no emitter can light p. */
int sunlit__light_tree_sample(const sunlit__light_tree *tree, const float p[3],
                              const float n[3], float u, int *light, float *pmf);

/* The probability sunlit__light_tree_sample gives `light` at p, n. */
float sunlit__light_tree_pmf(const sunlit__light_tree *tree, const float p[3], const float n[3],
                             int light);

/* The importance of one node at p, n (exposed for the tests' bound checks). */
float sunlit__light_tree_importance(const sunlit__light_tree_node *node, const float p[3],
                                    const float n[3]);

/* Every hittable emitter whose box the ray origin + t dir meets with
 * t < *t_max, nearest boxes first: hit(context, light, t_max) tests it and
 * may lower *t_max to its hit. The number of emitters tested. */
typedef void (*sunlit__light_tree_hit_fn)(void *context, int light, float *t_max);
int sunlit__light_tree_traverse(const sunlit__light_tree *tree, const float origin[3],
                                const float dir[3], float *t_max, sunlit__light_tree_hit_fn hit,
                                void *context);

#endif
