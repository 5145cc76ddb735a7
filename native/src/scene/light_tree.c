/*
 * light_tree.c — the light tree (light_tree.h): build, sampling, the
 * probability of an emitter, and the traversal that finds the lamps a ray
 * meets.
 *
 * Build: top-down, each node split where the surface area orientation
 * heuristic is least (pbrt-v4 lightsamplers.cpp, BVHLightSampler
 * EvaluateCost, after Conty Estevez and Kulla 2018): for each axis, 12
 * buckets of the emitters' box centres, and the cost of a side
 *
 *   power x M_omega(theta_o, theta_e) x area(box) x K_r,
 *   M_omega = 2 pi (1 - cos theta_o) + pi / 2 (2 theta_w sin theta_o
 *             - cos(theta_o - 2 theta_w) - 2 theta_o sin theta_o + cos theta_o),
 *   theta_w = min(theta_o + theta_e, pi),
 *
 * M_omega the solid-angle measure of the directions the side emits in and
 * K_r = the node's longest extent / its extent on the axis (which keeps
 * thin slabs from winning). A node whose emitters' centres coincide, and
 * every node past depth 32 (so that a path fits the 64 bits of a trail),
 * is split in the middle of its list instead.
 */
#include "light_tree.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PI_D 3.14159265358979323846
#define BUCKETS 12
/* Past this depth a node is split by count, so no path is longer than
 * 32 + 31 < 64 levels for up to 2^31 emitters. */
#define COST_SPLIT_DEPTH 32
/* The largest importance: two of them still add up to a finite float. */
#define MAX_IMPORTANCE 1e37f

/* A node's bounds while building: angles in radians, power in double. */
typedef struct build_bounds {
    double lo[3], hi[3];
    double axis[3];
    double theta_o, theta_e;
    double power;
    int hittable;
    int empty;
} build_bounds;

static double dot3d(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static build_bounds from_light(const sunlit__light_bounds *l)
{
    build_bounds b;
    for (int k = 0; k < 3; ++k) {
        b.lo[k] = l->lo[k];
        b.hi[k] = l->hi[k];
        b.axis[k] = l->axis[k];
    }
    b.theta_o = acos(fmax(-1.0, fmin(1.0, (double)l->cos_theta_o)));
    b.theta_e = acos(fmax(-1.0, fmin(1.0, (double)l->cos_theta_e)));
    b.power = l->power;
    b.hittable = l->hittable;
    b.empty = 0;
    return b;
}

/* The smallest cone holding both (pbrt-v4 DirectionCone Union). */
static void cone_union(const build_bounds *a0, const build_bounds *b0, build_bounds *out)
{
    const build_bounds *a = a0, *b = b0;
    if (b->theta_o > a->theta_o) {
        a = b0;
        b = a0;
    }
    double cos_d = fmax(-1.0, fmin(1.0, dot3d(a->axis, b->axis)));
    double theta_d = acos(cos_d);
    double axis[3] = {a->axis[0], a->axis[1], a->axis[2]};
    double theta_o;
    if (fmin(theta_d + b->theta_o, PI_D) <= a->theta_o) {
        theta_o = a->theta_o; /* b's cone lies inside a's */
    } else {
        theta_o = 0.5 * (a->theta_o + theta_d + b->theta_o);
        if (theta_o >= PI_D) {
            theta_o = PI_D;
        } else {
            /* Turn a's axis towards b's by theta_o - theta_a about their
             * common normal (Rodrigues; the normal is orthogonal to a). */
            double n[3] = {a->axis[1] * b->axis[2] - a->axis[2] * b->axis[1],
                           a->axis[2] * b->axis[0] - a->axis[0] * b->axis[2],
                           a->axis[0] * b->axis[1] - a->axis[1] * b->axis[0]};
            double len = sqrt(dot3d(n, n));
            if (!(len > 1e-12)) {
                theta_o = PI_D; /* opposite axes: every direction */
            } else {
                double r = theta_o - a->theta_o, c = cos(r), s = sin(r);
                for (int k = 0; k < 3; ++k)
                    n[k] /= len;
                double nxa[3] = {n[1] * a->axis[2] - n[2] * a->axis[1],
                                 n[2] * a->axis[0] - n[0] * a->axis[2],
                                 n[0] * a->axis[1] - n[1] * a->axis[0]};
                for (int k = 0; k < 3; ++k)
                    axis[k] = a->axis[k] * c + nxa[k] * s;
                double l = sqrt(dot3d(axis, axis));
                for (int k = 0; k < 3; ++k)
                    axis[k] /= l;
            }
        }
    }
    for (int k = 0; k < 3; ++k)
        out->axis[k] = axis[k];
    out->theta_o = theta_o;
}

static build_bounds bounds_union(const build_bounds *a, const build_bounds *b)
{
    if (a->empty)
        return *b;
    if (b->empty)
        return *a;
    build_bounds u;
    for (int k = 0; k < 3; ++k) {
        u.lo[k] = fmin(a->lo[k], b->lo[k]);
        u.hi[k] = fmax(a->hi[k], b->hi[k]);
    }
    cone_union(a, b, &u);
    u.theta_e = fmax(a->theta_e, b->theta_e);
    u.power = a->power + b->power;
    u.hittable = a->hittable || b->hittable;
    u.empty = 0;
    return u;
}

static double surface_area(const build_bounds *b)
{
    double d[3] = {b->hi[0] - b->lo[0], b->hi[1] - b->lo[1], b->hi[2] - b->lo[2]};
    return 2.0 * (d[0] * d[1] + d[1] * d[2] + d[2] * d[0]);
}

/* The solid-angle measure of the directions a node emits in (the cost's
 * M_omega, above). */
static double orientation_measure(double theta_o, double theta_e)
{
    double theta_w = fmin(theta_o + theta_e, PI_D);
    return 2.0 * PI_D * (1.0 - cos(theta_o)) +
           0.5 * PI_D *
               (2.0 * theta_w * sin(theta_o) - cos(theta_o - 2.0 * theta_w) -
                2.0 * theta_o * sin(theta_o) + cos(theta_o));
}

static double side_cost(const build_bounds *b, double k_r)
{
    if (b->empty)
        return 0.0;
    return b->power * orientation_measure(b->theta_o, b->theta_e) * surface_area(b) * k_r;
}

typedef struct builder {
    const sunlit__light_bounds *lights;
    build_bounds *leaf; /* per emitter */
    int *order;         /* the emitters in the tree, reordered as the nodes split them */
    sunlit__light_tree *tree;
} builder;

static void store_node(sunlit__light_tree_node *n, const build_bounds *b)
{
    for (int k = 0; k < 3; ++k) {
        n->lo[k] = (float)b->lo[k];
        n->hi[k] = (float)b->hi[k];
        n->axis[k] = (float)b->axis[k];
    }
    /* cos(pi / 2) is not 0 in floating point; a one-sided emitter's
     * spread must be exactly the horizon. */
    n->cos_theta_o = b->theta_o >= PI_D ? -1.0f : (float)cos(b->theta_o);
    n->cos_theta_e = fabs(b->theta_e - 0.5 * PI_D) < 1e-12 ? 0.0f : (float)cos(b->theta_e);
    n->power = (float)fmin(b->power, (double)FLT_MAX);
    n->hittable = b->hittable;
}

static double centre(const build_bounds *b, int axis)
{
    return 0.5 * (b->lo[axis] + b->hi[axis]);
}

/* Where to split order[begin, end): the count of the first side. */
static int choose_split(builder *bl, int begin, int end, int depth, const build_bounds *all)
{
    int count = end - begin, mid = begin + count / 2;
    if (depth >= COST_SPLIT_DEPTH)
        return mid;
    double clo[3] = {DBL_MAX, DBL_MAX, DBL_MAX}, chi[3] = {-DBL_MAX, -DBL_MAX, -DBL_MAX};
    for (int i = begin; i < end; ++i)
        for (int k = 0; k < 3; ++k) {
            double c = centre(&bl->leaf[bl->order[i]], k);
            clo[k] = fmin(clo[k], c);
            chi[k] = fmax(chi[k], c);
        }
    double extent[3], longest = 0.0;
    for (int k = 0; k < 3; ++k) {
        extent[k] = all->hi[k] - all->lo[k];
        longest = fmax(longest, extent[k]);
    }
    double best_cost = DBL_MAX;
    int best_axis = -1, best_bucket = -1;
    for (int axis = 0; axis < 3; ++axis) {
        double span = chi[axis] - clo[axis];
        if (!(span > 0.0))
            continue;
        build_bounds bucket[BUCKETS];
        for (int b = 0; b < BUCKETS; ++b)
            bucket[b].empty = 1;
        for (int i = begin; i < end; ++i) {
            const build_bounds *l = &bl->leaf[bl->order[i]];
            int b = (int)(BUCKETS * (centre(l, axis) - clo[axis]) / span);
            b = b < 0 ? 0 : (b >= BUCKETS ? BUCKETS - 1 : b);
            bucket[b] = bounds_union(&bucket[b], l);
        }
        double k_r = longest / extent[axis];
        /* Costs of every split after bucket s: sweep from each end. */
        build_bounds left = {.empty = 1}, right = {.empty = 1};
        double left_cost[BUCKETS - 1];
        for (int s = 0; s < BUCKETS - 1; ++s) {
            left = bounds_union(&left, &bucket[s]);
            left_cost[s] = left.empty ? -1.0 : side_cost(&left, k_r);
        }
        for (int s = BUCKETS - 2; s >= 0; --s) {
            right = bounds_union(&right, &bucket[s + 1]);
            if (left_cost[s] < 0.0 || right.empty)
                continue;
            double cost = left_cost[s] + side_cost(&right, k_r);
            if (cost < best_cost) {
                best_cost = cost;
                best_axis = axis;
                best_bucket = s;
            }
        }
    }
    if (best_axis < 0)
        return mid; /* the centres coincide */
    double span = chi[best_axis] - clo[best_axis];
    int i = begin, j = end - 1;
    while (i <= j) {
        const build_bounds *l = &bl->leaf[bl->order[i]];
        int b = (int)(BUCKETS * (centre(l, best_axis) - clo[best_axis]) / span);
        b = b < 0 ? 0 : (b >= BUCKETS ? BUCKETS - 1 : b);
        if (b <= best_bucket) {
            ++i;
        } else {
            int t = bl->order[i];
            bl->order[i] = bl->order[j];
            bl->order[j--] = t;
        }
    }
    return i > begin && i < end ? i : mid;
}

/* Builds the subtree of order[begin, end) at depth `depth` with path
 * `trail`, returning its bounds. */
static build_bounds build(builder *bl, int begin, int end, int depth, uint64_t trail)
{
    sunlit__light_tree *tree = bl->tree;
    int index = tree->node_count++;
    if (end - begin == 1) {
        int light = bl->order[begin];
        build_bounds b = bl->leaf[light];
        store_node(&tree->nodes[index], &b);
        tree->nodes[index].child = -1 - light;
        tree->trail[light] = trail;
        tree->depth[light] = (uint8_t)depth;
        return b;
    }
    build_bounds all = {.empty = 1};
    for (int i = begin; i < end; ++i)
        all = bounds_union(&all, &bl->leaf[bl->order[i]]);
    int split = choose_split(bl, begin, end, depth, &all);
    build_bounds a = build(bl, begin, split, depth + 1, trail);
    int second = tree->node_count;
    build_bounds b = build(bl, split, end, depth + 1, trail | (uint64_t)1 << depth);
    build_bounds u = bounds_union(&a, &b);
    store_node(&tree->nodes[index], &u);
    tree->nodes[index].child = second;
    return u;
}

void sunlit__light_tree_free(sunlit__light_tree *tree)
{
    free(tree->nodes);
    free(tree->trail);
    free(tree->depth);
    memset(tree, 0, sizeof *tree);
}

sunlit_status sunlit__light_tree_build(sunlit__light_tree *tree,
                                       const sunlit__light_bounds *lights, int count)
{
    memset(tree, 0, sizeof *tree);
    if (count <= 0)
        return SUNLIT_OK;
    tree->light_count = count;
    tree->trail = sunlit__calloc_array((size_t)count, sizeof *tree->trail, "light tree paths");
    tree->depth = sunlit__alloc_array((size_t)count, sizeof *tree->depth, "light tree depths");
    builder bl = {lights, NULL, NULL, tree};
    bl.leaf = sunlit__alloc_array((size_t)count, sizeof *bl.leaf, "light tree leaves");
    bl.order = sunlit__alloc_array((size_t)count, sizeof *bl.order, "light tree order");
    if (!tree->trail || !tree->depth || !bl.leaf || !bl.order) {
        free(bl.leaf);
        free(bl.order);
        sunlit__light_tree_free(tree);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    int in_tree = 0;
    for (int k = 0; k < count; ++k) {
        tree->depth[k] = SUNLIT__LIGHT_TREE_ABSENT;
        bl.leaf[k] = from_light(&lights[k]);
        if (lights[k].power > 0.0f && isfinite(lights[k].power))
            bl.order[in_tree++] = k;
    }
    if (in_tree > 0) {
        tree->nodes = sunlit__alloc_array((size_t)(2 * in_tree - 1), sizeof *tree->nodes,
                                          "light tree nodes");
        if (!tree->nodes) {
            free(bl.leaf);
            free(bl.order);
            sunlit__light_tree_free(tree);
            return SUNLIT_ERROR_OUT_OF_MEMORY;
        }
        build(&bl, 0, in_tree, 0, 0);
    }
    free(bl.leaf);
    free(bl.order);
    return SUNLIT_OK;
}

/* ---- importance and sampling ----------------------------------------------------- */

/* Plain comparisons, which compile to one instruction each: the C
 * library's fminf and fmaxf treat NaN specially and are calls here, a
 * fifth of a many-lamp render's time. The inputs below are finite. */
static inline float min_f(float a, float b)
{
    return a < b ? a : b;
}

static inline float max_f(float a, float b)
{
    return a > b ? a : b;
}

float sunlit__light_tree_importance(const sunlit__light_tree_node *n, const float p[3],
                                    const float normal[3])
{
    float d[3], radius2 = 0.0f;
    for (int k = 0; k < 3; ++k) {
        float half = 0.5f * (n->hi[k] - n->lo[k]);
        d[k] = p[k] - (n->lo[k] + half);
        radius2 += half * half;
    }
    float dist2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    /* Within the box's bounding sphere, distance is no guide: its radius. */
    float d2 = max_f(dist2, radius2);
    float cos_w = 1.0f;
    if (dist2 > 0.0f) {
        cos_w = (n->axis[0] * d[0] + n->axis[1] * d[1] + n->axis[2] * d[2]) / sqrtf(dist2);
        cos_w = max_f(-1.0f, min_f(1.0f, cos_w));
    }
    float sin_w = sqrtf(max_f(0.0f, 1.0f - cos_w * cos_w));
    /* theta_b, the half-angle of the bounding sphere from p (pi inside). */
    float cos_b = -1.0f, sin_b = 0.0f;
    if (dist2 > radius2) {
        float sin2 = radius2 / dist2;
        cos_b = sqrtf(1.0f - sin2);
        sin_b = sqrtf(sin2);
    }
    /* theta_x = max(0, theta_w - theta_o), then theta' = max(0, theta_x -
     * theta_b), by the angle-difference identities. */
    float cos_o = n->cos_theta_o, sin_o = sqrtf(max_f(0.0f, 1.0f - cos_o * cos_o));
    float cos_x = 1.0f, sin_x = 0.0f;
    if (cos_w < cos_o) {
        cos_x = cos_w * cos_o + sin_w * sin_o;
        sin_x = sin_w * cos_o - cos_w * sin_o;
    }
    float cos_p = 1.0f;
    if (cos_x < cos_b)
        cos_p = cos_x * cos_b + sin_x * sin_b;
    if (cos_p <= n->cos_theta_e)
        return 0.0f;
    float importance = n->power * cos_p / d2;
    if (normal && dist2 > 0.0f) {
        /* The receiver's cosine, bounded over the sphere: cos(max(0,
         * theta_i - theta_b)), theta_i from |n . (c - p)| / |c - p|. */
        float cos_i = fabsf(normal[0] * d[0] + normal[1] * d[1] + normal[2] * d[2]) /
                      sqrtf(dist2);
        cos_i = min_f(1.0f, cos_i);
        if (cos_i < cos_b) {
            float sin_i = sqrtf(max_f(0.0f, 1.0f - cos_i * cos_i));
            importance *= max_f(0.0f, cos_i * cos_b + sin_i * sin_b);
        }
    }
    return importance < MAX_IMPORTANCE ? importance : MAX_IMPORTANCE; /* also d2 = 0 */
}

/* The probability of the first child of interior node n at p; -1 when
 * neither child can light p. One function for sampling and for the
 * probability afterwards, so both make the same floats. */
static float first_child_probability(const sunlit__light_tree *tree, int n, const float p[3],
                                     const float normal[3])
{
    float a = sunlit__light_tree_importance(&tree->nodes[n + 1], p, normal);
    float b = sunlit__light_tree_importance(&tree->nodes[tree->nodes[n].child], p, normal);
    if (!(a + b > 0.0f))
        return -1.0f;
    return a / (a + b);
}

int sunlit__light_tree_sample(const sunlit__light_tree *tree, const float p[3],
                              const float normal[3], float u, int *light, float *pmf)
{
    if (tree->node_count == 0 ||
        !(sunlit__light_tree_importance(&tree->nodes[0], p, normal) > 0.0f))
        return 0;
    int n = 0;
    float probability = 1.0f;
    while (tree->nodes[n].child >= 0) {
        float first = first_child_probability(tree, n, p, normal);
        if (first < 0.0f)
            return 0;
        /* u is rescaled into the chosen side, so one number walks the tree. */
        if (u < first) {
            u = min_f(u / first, 0x1.fffffep-1f);
            probability *= first;
            n = n + 1;
        } else {
            u = min_f((u - first) / (1.0f - first), 0x1.fffffep-1f);
            probability *= 1.0f - first;
            n = tree->nodes[n].child;
        }
    }
    if (!(probability > 0.0f))
        return 0;
    *light = -1 - tree->nodes[n].child;
    *pmf = probability;
    return 1;
}

float sunlit__light_tree_pmf(const sunlit__light_tree *tree, const float p[3], const float normal[3],
                             int light)
{
    if (light < 0 || light >= tree->light_count ||
        tree->depth[light] == SUNLIT__LIGHT_TREE_ABSENT ||
        !(sunlit__light_tree_importance(&tree->nodes[0], p, normal) > 0.0f))
        return 0.0f;
    int n = 0;
    float probability = 1.0f;
    for (int level = 0; level < tree->depth[light]; ++level) {
        float first = first_child_probability(tree, n, p, normal);
        if (first < 0.0f)
            return 0.0f;
        if (tree->trail[light] >> level & 1u) {
            probability *= 1.0f - first;
            n = tree->nodes[n].child;
        } else {
            probability *= first;
            n = n + 1;
        }
    }
    return probability;
}

/* ---- rays --------------------------------------------------------------------- */

/* The slab test, [0, t_max]. inv holds 1 / dir with a zero component
 * taken as 1e-30 (inv 1e30, finite), so no 0 x inf makes a NaN: a ray
 * along an axis gets an interval of +-1e30 x the offsets, unbounded where
 * the origin is inside that slab, empty where it is outside. */
static int box_hit(const sunlit__light_tree_node *n, const float o[3], const float inv[3],
                   float t_max)
{
    float near = 0.0f, far = t_max;
    for (int k = 0; k < 3; ++k) {
        float t0 = (n->lo[k] - o[k]) * inv[k], t1 = (n->hi[k] - o[k]) * inv[k];
        near = max_f(near, min_f(t0, t1));
        far = min_f(far, max_f(t0, t1));
    }
    return near <= far;
}

int sunlit__light_tree_traverse(const sunlit__light_tree *tree, const float origin[3],
                                const float dir[3], float *t_max, sunlit__light_tree_hit_fn hit,
                                void *context)
{
    if (tree->node_count == 0 || !tree->nodes[0].hittable)
        return 0;
    float inv[3];
    for (int k = 0; k < 3; ++k)
        inv[k] = 1.0f / (dir[k] != 0.0f ? dir[k] : 1e-30f);
    /* Depth first; a path is at most 64 levels, so the stack at most 65. */
    int stack[72], top = 0, tested = 0;
    stack[top++] = 0;
    while (top > 0) {
        int n = stack[--top];
        const sunlit__light_tree_node *node = &tree->nodes[n];
        if (!node->hittable || !box_hit(node, origin, inv, *t_max))
            continue;
        if (node->child < 0) {
            hit(context, -1 - node->child, t_max);
            ++tested;
            continue;
        }
        stack[top++] = node->child;
        stack[top++] = n + 1;
    }
    return tested;
}
