/*
 * bench_scene_scale.c — what scenes cost as they grow (issue "Speed and
 * memory", scale): commit time and memory for a grid mesh of 10k, 100k and
 * 1M triangles with per-vertex normals, and for 1 and 1000 instances of a
 * 100k mesh; then a moved instance and a replaced mesh. Memory: the
 * scene's own figures (sunlit_scene_info: mesh arrays, per-corner
 * attributes, instances, Embree's BVH bytes from its memory monitor) and
 * the process's resident set (VmRSS) growth. Per-triangle and
 * per-instance bytes are printed against the budgets (<= 64 bytes per
 * triangle for positions, indices, per-vertex normals and material ids;
 * <= 256 bytes per instance). Prints figures; never a test.
 */
#include "sunlit.h"
#include "bench_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static long rss_kib(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    if (!f)
        return -1;
    char line[256];
    long kib = -1;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "VmRSS: %ld kB", &kib) == 1)
            break;
    fclose(f);
    return kib;
}

/* A grid of about `triangles` triangles (2 n^2), flat in z with a small
 * wave, per-vertex normals, one material per row of cells. */
static int add_grid(sunlit_scene *scene, int64_t triangles, int with_materials, int mesh_id)
{
    int n = 1;
    while (2LL * n * n < triangles)
        ++n;
    int64_t vc = (int64_t)(n + 1) * (n + 1), tc = 2LL * n * n;
    float *pos = malloc(sizeof(float) * 3 * vc), *nor = malloc(sizeof(float) * 3 * vc);
    uint32_t *idx = malloc(sizeof(uint32_t) * 3 * tc), *mat = malloc(sizeof(uint32_t) * tc);
    if (!pos || !nor || !idx || !mat) {
        fprintf(stderr, "out of memory\n");
        exit(1);
    }
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
            int64_t v = (int64_t)i * (n + 1) + j;
            pos[3 * v] = (float)j / n;
            pos[3 * v + 1] = (float)i / n;
            pos[3 * v + 2] = 0.01f * (float)((i * 7 + j * 13) % 5);
            nor[3 * v] = 0, nor[3 * v + 1] = 0, nor[3 * v + 2] = 1;
        }
    int64_t t = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            uint32_t a = (uint32_t)(i * (n + 1) + j), b = a + (uint32_t)n + 1;
            uint32_t q[6] = {a, a + 1, b + 1, a, b + 1, b};
            memcpy(idx + 3 * t, q, sizeof q);
            mat[t] = mat[t + 1] = (uint32_t)(i % 2);
            t += 2;
        }
    sunlit_mesh_params p;
    sunlit_mesh_params_init(&p);
    p.vertex_count = vc;
    p.positions = pos;
    p.triangle_count = tc;
    p.indices = idx;
    p.normal_mode = SUNLIT_ATTRIBUTE_PER_VERTEX;
    p.normals = nor;
    p.material_indices = with_materials ? mat : NULL;
    int id = mesh_id;
    sunlit_status s = mesh_id < 0 ? sunlit_scene_add_mesh(scene, &p, &id)
                                  : sunlit_scene_replace_mesh(scene, mesh_id, &p);
    if (s != SUNLIT_OK) {
        fprintf(stderr, "add mesh: %s\n", sunlit_last_error());
        exit(1);
    }
    free(pos);
    free(nor);
    free(idx);
    free(mat);
    return id;
}

static void place(double m[16], int k)
{
    memset(m, 0, 16 * sizeof(double));
    m[0] = m[5] = m[10] = m[15] = 1.0;
    m[3] = 1.1 * (k % 32);
    m[7] = 1.1 * (k / 32);
}

static void report(const char *label, sunlit_scene *scene, double seconds, long rss_before)
{
    sunlit_scene_info info;
    sunlit_scene_info_init(&info);
    sunlit_scene_get_info(scene, &info);
    double tri = (double)info.triangle_count;
    printf("%-26s commit %7.3f s  triangles %9lld (instanced %11lld)  mesh %6.1f B/tri "
           "(budget 64)  instances %6.1f B/inst (budget 256)  embree %6.1f B/tri "
           "%7.1f MiB  rss +%7.1f MiB\n",
           label, seconds, (long long)info.triangle_count,
           (long long)info.instanced_triangle_count, info.mesh_bytes / tri,
           info.instance_count ? (double)info.instance_bytes / info.instance_count : 0.0,
           info.embree_bytes / tri, info.embree_bytes / 1048576.0,
           (rss_kib() - rss_before) / 1024.0);
}

static sunlit_scene *new_scene(void)
{
    sunlit_scene *scene = NULL;
    if (sunlit_scene_create(NULL, &scene) != SUNLIT_OK) {
        fprintf(stderr, "scene: %s\n", sunlit_last_error());
        exit(1);
    }
    sunlit_material_params mp;
    sunlit_material_params_init(&mp);
    for (int k = 0; k < 2; ++k) {
        sunlit_material *m = NULL;
        int index;
        sunlit_material_create(&mp, &m);
        sunlit_scene_add_material(scene, m, &index);
        sunlit_material_release(m);
    }
    return scene;
}

static double commit(sunlit_scene *scene)
{
    double t0 = bench_now();
    if (sunlit_scene_commit(scene) != SUNLIT_OK) {
        fprintf(stderr, "commit: %s\n", sunlit_last_error());
        exit(1);
    }
    return bench_now() - t0;
}

int main(void)
{
    /* A scene made and dropped first, so Embree's one-time start-up is not
     * counted in the first row. */
    sunlit_scene *warm = new_scene();
    add_grid(warm, 1000, 0, -1);
    commit(warm);
    sunlit_scene_destroy(warm);

    const int64_t sizes[3] = {10000, 100000, 1000000};
    for (int k = 0; k < 3; ++k) {
        long rss = rss_kib();
        sunlit_scene *scene = new_scene();
        int mesh = add_grid(scene, sizes[k], 1, -1);
        double m[16];
        place(m, 0);
        int inst;
        sunlit_scene_add_instance(scene, mesh, m, &inst);
        double s = commit(scene);
        char label[64];
        snprintf(label, sizeof label, "mesh %lldk, 1 instance", (long long)(sizes[k] / 1000));
        report(label, scene, s, rss);
        sunlit_scene_destroy(scene);
    }
    for (int count = 1; count <= 1000; count *= 1000) {
        long rss = rss_kib();
        sunlit_scene *scene = new_scene();
        int mesh = add_grid(scene, 100000, 1, -1);
        for (int k = 0; k < count; ++k) {
            double m[16];
            place(m, k);
            int inst;
            sunlit_scene_add_instance(scene, mesh, m, &inst);
        }
        double s = commit(scene);
        char label[64];
        snprintf(label, sizeof label, "mesh 100k, %d instances", count);
        report(label, scene, s, rss);
        if (count == 1000) {
            /* the viewport's edits: one instance moved, then the mesh replaced */
            double m[16];
            place(m, 2000);
            sunlit_scene_set_instance_transform(scene, 500, m);
            s = commit(scene);
            report("  one instance moved", scene, s, rss);
            add_grid(scene, 100000, 1, mesh);
            s = commit(scene);
            report("  mesh replaced", scene, s, rss);
        }
        sunlit_scene_destroy(scene);
    }
    return 0;
}
