/*
 * test_integrator.c — light transport against analytic answers (white-box:
 * links the object library and calls sunlit__integrate on camera rays made
 * here; no render module). Every tolerance is a multiple of the estimate's
 * own standard error, plus float rounding where an estimator is exact.
 *
 *   - furnaces: a convex Lambertian sphere and box of albedo rho under a
 *     uniform map of radiance L give rho L; a GGX conductor with F = 1 gives
 *     L times its single-scattering directional albedo, integrated here
 *     independently from sunlit__material_eval;
 *   - closed diffuse enclosures: uniform emission gives Le / (1 - rho), and
 *     Le sum_k<=B+1 rho^k with max_bounces B, booked by depth; an emissive
 *     face gives the area-mean Le A_e / (A (1 - rho));
 *   - a plane under one parallel source: rho E cos(theta) / pi, exact for a
 *     delta; a slab's shadow edge is a step for a delta and has the cone's
 *     penumbra profile and width ((2 h + d) tan(alpha) for a slab of
 *     thickness d, 2 h tan(alpha) when thin);
 *   - MIS: light-only, BSDF-only and MIS agree within noise, and MIS's
 *     variance is not larger than the better of the two;
 *   - robustness: the same image at scales 1e-3, 1 and 1e4, no acne, no
 *     light through closed surfaces or through smooth-shading normals;
 *   - ray recording: the record holds exactly the rays traced, and raw
 *     Embree finds the same hits.
 * The energy of the whole chain (extraction against the original map) is
 * in test_integrator_chain.c.
 */
#include "integrator_scenes.h"

#include <stdio.h>

/* Per-pixel checks use 5 sigma: with a few hundred pixels per test the
 * chance of a false alarm stays below 1e-4 (Bonferroni). Aggregates use 4. */
#define PIXEL_SIGMAS 5.0
#define MEAN_SIGMAS 4.0

static const sunlit__strategy strategies[3] = {SUNLIT__STRATEGY_MIS,
                                               SUNLIT__STRATEGY_LIGHTS_ONLY,
                                               SUNLIT__STRATEGY_BSDF_ONLY};
static const char *strategy_names[3] = {"MIS", "lights only", "BSDF only"};

/* ---- furnaces ------------------------------------------------------------------ */

static void furnace_case(const char *what, sunlit_scene *scene, const it_ray *rays, int count,
                         double rho, double expected, double background)
{
    it_pixel *px = calloc((size_t)count, sizeof *px);
    for (int si = 0; si < 3; ++si) {
        const int bounces[2] = {8, 0};
        for (int bi = 0; bi < 2; ++bi) {
            sunlit__integrator_params ip = it_params(bounces[bi], strategies[si]);
            it_trace(scene, &ip, rays, count, 32, 17 + bi, px, NULL);
            int hits = 0, bad = 0, bad_background = 0, bad_books = 0, bad_depth = 0,
                bad_albedo = 0;
            it_stat all = {0, 0, 0};
            double worst = 0.0, worst_own = 0.0;
            /* Every hit pixel draws from the same distribution here (a
             * uniform map, a convex Lambertian object: neither the light,
             * the BSDF nor either sampler depends on the normal), so the
             * per-sample variance is pooled over the hit pixels. A pixel's
             * own variance from 32 samples is itself noisy: the estimator is
             * skewed (light samples below the horizon give 0), and a pixel
             * whose few samples happen to lie close together shows a small
             * s and a large |m - mu| / s (the t statistic's heavy tail). That
             * is what put one pixel of 112 at 5.3 sigma. The pooled sigma
             * from ~3600 samples is exact to ~2%, so the per-pixel z is a
             * standardised mean of 32 bounded samples, close to normal. */
            double pooled = 0.0;
            int64_t pooled_n = 0;
            for (int i = 0; i < count; ++i)
                if (px[i].covered != 0.0) {
                    pooled += it_variance(&px[i].y) * (double)(px[i].y.n - 1);
                    pooled_n += px[i].y.n - 1;
                }
            pooled = pooled_n > 0 ? pooled / (double)pooled_n : 0.0;
            for (int i = 0; i < count; ++i) {
                bad_books += px[i].bad_books;
                if (px[i].covered == 0.0) {
                    bad_background += fabs(it_mean(&px[i].y) - background) > 1e-6 * background;
                    continue;
                }
                ++hits;
                double m = it_mean(&px[i].y), se = sqrt(pooled / (double)px[i].y.n);
                double z = fabs(m - expected) / (se + 1e-6 * expected);
                worst_own = fmax(worst_own, fabs(m - expected) / (it_stderr(&px[i].y) + 1e-6 * expected));
                worst = fmax(worst, z);
                bad += z > PIXEL_SIGMAS;
                it_stat_add(&all, m);
                /* A convex object under a map: everything is direct light. */
                double total = px[i].y.sum;
                bad_depth += fabs(px[i].by_depth[1] - total) > 1e-5 * total;
                bad_albedo += fabs(px[i].albedo[0] - rho) > 1e-6;
            }
            double m = it_mean(&all), se = it_stderr(&all);
            printf("  %s, %s, max_bounces %d: %d pixels, mean %.6f (expected %.6f, se %.2g), "
                   "worst pixel %.2f sigma (own sigma: %.2f)\n",
                   what, strategy_names[si], bounces[bi], hits, m, expected, se, worst, worst_own);
            CHECK(hits > count / 4);
            CHECK(bad == 0);
            CHECK(fabs(m - expected) <= MEAN_SIGMAS * se + 1e-6 * expected);
            CHECK(bad_background == 0);
            CHECK(bad_books == 0);
            CHECK(bad_depth == 0);
            CHECK(bad_albedo == 0);
        }
    }
    free(px);
}

/* A convex Lambertian object of albedo rho in a uniform map of radiance L:
 * every direction above every point sees the map, so L_o = rho L, direct
 * light only, at every max_bounces; the background is L itself. */
static void test_furnace_lambert(void)
{
    const double rho = 0.7, radiance = 2.0;
    sunlit_image *map = NULL;
    float grey[3] = {(float)radiance, (float)radiance, (float)radiance};
    CHECK_OK(sunlit_image_create(64, 32, NULL, &map));
    float *p = sunlit_image_pixels_mutable(map);
    for (int i = 0; i < 64 * 32; ++i)
        memcpy(p + 3 * i, grey, sizeof grey);
    sunlit_environment *env = it_environment(map, NULL, 1, 1.0);

    double dir[3] = {-0.4, -1.0, -0.3}, u[3] = {1.3, -0.52, 0.0}, v[3] = {-0.3, -0.12, 1.3};
    for (int shape = 0; shape < 2; ++shape) {
        sunlit_material *m = it_lambert(rho, 0.0);
        sunlit_scene *scene = it_scene(&m, 1);
        it_mesh mesh = {0};
        double c[3] = {0.0, 0.0, 0.0};
        if (shape == 0) {
            it_mesh_sphere(&mesh, c, 1.0, 24, 48, 0, 0);
        } else {
            double lo[3] = {-0.7, -0.5, -0.6}, hi[3] = {0.7, 0.5, 0.6};
            uint32_t mats[6] = {0, 0, 0, 0, 0, 0};
            it_mesh_box(&mesh, lo, hi, 0, mats);
        }
        it_scene_add(scene, &mesh, NULL);
        it_mesh_free(&mesh);
        CHECK_OK(sunlit_scene_set_environment(scene, env));
        CHECK_OK(sunlit_scene_commit(scene));
        double centre[3] = {-5.0 * dir[0], -5.0 * dir[1], -5.0 * dir[2]};
        it_ray *rays = it_ortho_rays(centre, u, v, dir, 16, 16);
        furnace_case(shape == 0 ? "Lambert sphere" : "Lambert box", scene, rays, 256, rho,
                     rho * radiance, radiance);
        free(rays);
        sunlit_scene_destroy(scene);
    }
    sunlit_environment_destroy(env);
    sunlit_image_destroy(map);
}

/* Directional albedo E(mu_o) = integral of f cos over the hemisphere, by a
 * midpoint rule in (cos theta_i, phi), from the material's own eval: the
 * reference the integrator must reproduce under a uniform map. */
static double directional_albedo(const sunlit__material *m, double mu_o)
{
    const int n_mu = 1200, n_phi = 600;
    float wo[3] = {(float)sqrt(1.0 - mu_o * mu_o), 0.0f, (float)mu_o};
    double sum = 0.0;
    for (int i = 0; i < n_mu; ++i) {
        double mu = (i + 0.5) / n_mu, s = sqrt(1.0 - mu * mu);
        double row = 0.0;
        for (int j = 0; j < n_phi; ++j) {
            /* phi over [0, pi], doubled: the lobe is symmetric about the
             * plane of incidence. */
            double ph = IT_PI * (j + 0.5) / n_phi;
            float wi[3] = {(float)(s * cos(ph)), (float)(s * sin(ph)), (float)mu}, f[3];
            sunlit__material_eval(m, wo, wi, f);
            row += f[0];
        }
        sum += row;
    }
    return sum * (2.0 * IT_PI / n_phi) / n_mu;
}

/* A rough conductor with F = 1 on a plane under a uniform map: the only
 * loss is the single-scattering model's (masking without the multiple
 * scattering it removes), L E(mu_o). */
static void test_furnace_conductor(void)
{
    const double radiance = 1.5, alpha = 0.5;
    sunlit_image *map = NULL;
    CHECK_OK(sunlit_image_create(32, 16, NULL, &map));
    float *p = sunlit_image_pixels_mutable(map);
    for (int i = 0; i < 32 * 16 * 3; ++i)
        p[i] = (float)radiance;
    sunlit_environment *env = it_environment(map, NULL, 1, 1.0);
    const double angles[3] = {0.0, 45.0, 75.0};
    double albedo[3];
    sunlit_material *m = it_conductor(alpha, 1.0);
    for (int a = 0; a < 3; ++a)
        albedo[a] = directional_albedo(sunlit__material_node(m), cos(angles[a] * IT_PI / 180.0));
    sunlit_scene *scene = it_scene(&m, 1);
    it_mesh mesh = {0};
    double lo[2] = {-100.0, -100.0}, hi[2] = {100.0, 100.0};
    it_mesh_rectangle(&mesh, 2, 0.0, lo, hi, 1, 0);
    it_scene_add(scene, &mesh, NULL);
    it_mesh_free(&mesh);
    CHECK_OK(sunlit_scene_set_environment(scene, env));
    CHECK_OK(sunlit_scene_commit(scene));

    for (int a = 0; a < 3; ++a) {
        double th = angles[a] * IT_PI / 180.0;
        double e = albedo[a];
        double dir[3] = {-sin(th), 0.0, -cos(th)};
        double centre[3] = {10.0 * sin(th), 0.0, 10.0 * cos(th)};
        double u[3] = {0.0, 1.0, 0.0}, v[3] = {cos(th), 0.0, -sin(th)};
        it_ray *rays = it_ortho_rays(centre, u, v, dir, 4, 4);
        it_pixel px[16];
        for (int si = 0; si < 3; ++si) {
            sunlit__integrator_params ip = it_params(8, strategies[si]);
            it_trace(scene, &ip, rays, 16, 512, 3 + 10 * a + si, px, NULL);
            /* The mean over all paths; its standard error from the pooled
             * per-sample variances (16 pixel means alone would estimate it
             * with 18 % error). */
            double mean = 0.0, var = 0.0;
            for (int i = 0; i < 16; ++i) {
                mean += it_mean(&px[i].y) / 16.0;
                var += it_variance(&px[i].y) / px[i].y.n / 256.0;
            }
            double se = sqrt(var);
            printf("  conductor alpha %.1f at %2.0f deg, %s: L_o / L = %.5f, E(mu_o) = %.5f "
                   "(se %.1e; loss %.1f%%)\n",
                   alpha, angles[a], strategy_names[si], mean / radiance, e,
                   se / radiance, 100.0 * (1.0 - e));
            CHECK(fabs(mean - radiance * e) <= MEAN_SIGMAS * se + 1e-5 * radiance);
        }
        /* The test can tell a loss from none: the loss is many sigma. */
        if (a == 2)
            CHECK(1.0 - e > 0.02);
        free(rays);
    }
    sunlit_scene_destroy(scene);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(map);
}

/* ---- closed enclosures ---------------------------------------------------------- */

/* A closed cube, normals inward, every face Lambertian rho emitting Le:
 * L = Le + rho L everywhere, so L = Le / (1 - rho); truncated at B + 1
 * scatterings (max_bounces B), L = Le sum_{k=0}^{B+1} rho^k, depth k
 * carrying Le rho^k. */
/* Light-only sampling is left out of the enclosures: area sampling of a
 * wall from a point near a corner has infinite variance (the geometry term
 * of two perpendicular faces at the shared edge goes as a b / (a^2 + b^2)^2,
 * whose square is not integrable), so its sample standard error cannot bound
 * anything. MIS removes that singularity through the BSDF strategy. */
static const int enclosure_strategies[2] = {0, 2};

static void test_enclosure_uniform(void)
{
    const double rho = 0.5, le = 1.0;
    sunlit_material *m = it_lambert(rho, le);
    sunlit_scene *scene = it_scene(&m, 1);
    it_mesh mesh = {0};
    double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    uint32_t mats[6] = {0, 0, 0, 0, 0, 0};
    it_mesh_box(&mesh, lo, hi, 1, mats);
    it_scene_add(scene, &mesh, NULL);
    it_mesh_free(&mesh);
    CHECK_OK(sunlit_scene_commit(scene));
    CHECK(sunlit__scene_has_local_lights(scene));

    double eye[3] = {0.1, -0.2, 0.05}, target[3] = {1.0, 0.3, 0.2};
    it_ray *rays = it_pinhole_rays(eye, target, 150.0, 8, 8);
    it_pixel px[64];
    const int bounce_cases[3] = {0, 2, 200};
    for (int sj = 0; sj < 2; ++sj) {
        int si = enclosure_strategies[sj];
        for (int bc = 0; bc < 3; ++bc) {
            int b = bounce_cases[bc];
            sunlit__integrator_params ip = it_params(b, strategies[si]);
            ip.rr_start_bounce = b > 100 ? 3 : 1000;
            it_trace(scene, &ip, rays, 64, 96, 5, px, NULL);
            double expected = 0.0;
            for (int k = 0; k <= (b > 100 ? 400 : b + 1); ++k)
                expected += le * pow(rho, k);
            it_stat all = {0, 0, 0};
            int bad = 0, books = 0;
            double depth_sum[4] = {0, 0, 0, 0};
            int64_t paths = 0;
            for (int i = 0; i < 64; ++i) {
                double mean = it_mean(&px[i].y), se = it_stderr(&px[i].y);
                bad += fabs(mean - expected) > PIXEL_SIGMAS * se + 1e-5 * expected;
                it_stat_add(&all, mean);
                books += px[i].bad_books;
                for (int d = 0; d < 4; ++d)
                    depth_sum[d] += px[i].by_depth[d];
                paths += px[i].y.n;
            }
            double mean = it_mean(&all), se = it_stderr(&all);
            printf("  enclosure rho %.1f, %s, max_bounces %d: L = %.5f, expected %.5f (se %.1e);"
                   " depth 0..2: %.4f %.4f %.4f\n",
                   rho, strategy_names[si], b, mean, expected, se, depth_sum[0] / paths,
                   depth_sum[1] / paths, depth_sum[2] / paths);
            CHECK(bad == 0);
            CHECK(books == 0);
            CHECK(fabs(mean - expected) <= MEAN_SIGMAS * se + 1e-5 * expected);
            /* Depth 0 is the emission seen directly, exact; depth 1 and 2
             * are Le rho and Le rho^2 within noise (bounded by the total's
             * standard error per pixel times the pixel count's root). */
            CHECK_REL(depth_sum[0] / paths, le, 1e-5);
            double tol = MEAN_SIGMAS * se * 2.0 + 1e-5;
            CHECK(fabs(depth_sum[1] / paths - le * rho) <= tol);
            if (b >= 1)
                CHECK(fabs(depth_sum[2] / paths - le * rho * rho) <= tol);
            else
                CHECK(depth_sum[2] == 0.0);
        }
    }
    free(rays);
    sunlit_scene_destroy(scene);
}

/* A closed cube whose top face alone emits Le, every face of albedo rho.
 * The emitted power pi Le A_e, reflected with rho at every bounce, all of
 * it reaching some face, makes the total exitance pi Le A_e / (1 - rho);
 * rays that start uniformly over the faces in cosine-distributed directions
 * (uniform lines) end uniformly over the faces, so their mean radiance is
 * the area mean, Le A_e / (A (1 - rho)) = Le / (6 (1 - rho)); depth k
 * carries Le rho^k / 6. */
static void test_enclosure_patch(void)
{
    const double rho = 0.6, le = 3.0;
    sunlit_material *mats_h[2] = {it_lambert(rho, 0.0), it_lambert(rho, le)};
    sunlit_scene *scene = it_scene(mats_h, 2);
    it_mesh mesh = {0};
    double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    uint32_t mats[6] = {0, 0, 0, 0, 0, 1}; /* face 5: z high, the ceiling */
    it_mesh_box(&mesh, lo, hi, 1, mats);
    it_scene_add(scene, &mesh, NULL);
    it_mesh_free(&mesh);
    CHECK_OK(sunlit_scene_commit(scene));

    const int count = 3000;
    it_ray *rays = malloc(count * sizeof *rays);
    sunlit__sampler rng;
    sunlit__sampler_start(&rng, 1, 2, 3, 4);
    for (int i = 0; i < count; ++i) {
        int face = (int)(sunlit__sampler_next(&rng) * 6.0f) % 6;
        int axis = face / 2, high = face % 2;
        double inward = high ? -1.0 : 1.0;
        double pt[3], d[3];
        pt[axis] = high ? 1.0 : -1.0;
        pt[(axis + 1) % 3] = 2.0 * sunlit__sampler_next(&rng) - 1.0;
        pt[(axis + 2) % 3] = 2.0 * sunlit__sampler_next(&rng) - 1.0;
        /* Cosine-distributed about the inward normal (Malley's method). */
        double r = sqrt(sunlit__sampler_next(&rng)), ph = 2.0 * IT_PI * sunlit__sampler_next(&rng);
        d[(axis + 1) % 3] = r * cos(ph);
        d[(axis + 2) % 3] = r * sin(ph);
        d[axis] = inward * sqrt(fmax(0.0, 1.0 - r * r));
        for (int k = 0; k < 3; ++k) {
            rays[i].origin[k] = (float)(pt[k] + (k == axis ? inward * 1e-5 : 0.0));
            rays[i].direction[k] = (float)d[k];
        }
    }
    it_pixel *px = calloc(count, sizeof *px);
    for (int sj = 0; sj < 2; ++sj) {
        int si = enclosure_strategies[sj];
        sunlit__integrator_params ip = it_params(400, strategies[si]);
        it_trace(scene, &ip, rays, count, 8, 9, px, NULL);
        it_stat all = {0, 0, 0};
        double depth[3] = {0, 0, 0};
        it_stat depth_stat[3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
        int books = 0;
        for (int i = 0; i < count; ++i) {
            it_stat_add(&all, it_mean(&px[i].y));
            books += px[i].bad_books;
            for (int d = 0; d < 3; ++d) {
                depth[d] += px[i].by_depth[d];
                it_stat_add(&depth_stat[d], px[i].by_depth[d] / px[i].y.n);
            }
        }
        double expected = le / (6.0 * (1.0 - rho));
        double mean = it_mean(&all), se = it_stderr(&all);
        printf("  emissive ceiling, %s: mean L = %.5f, expected %.5f (se %.1e); depth 1 %.5f "
               "(%.5f), depth 2 %.5f (%.5f)\n",
               strategy_names[si], mean, expected, se, it_mean(&depth_stat[1]),
               le * rho / 6.0, it_mean(&depth_stat[2]), le * rho * rho / 6.0);
        CHECK(fabs(mean - expected) <= MEAN_SIGMAS * se);
        CHECK(se < 0.02 * expected); /* the check can see a 10% error */
        CHECK(books == 0);
        for (int d = 0; d < 3; ++d)
            CHECK(fabs(it_mean(&depth_stat[d]) - le * pow(rho, d) / 6.0) <=
                  MEAN_SIGMAS * it_stderr(&depth_stat[d]) + 1e-6);
    }
    free(px);
    free(rays);
    sunlit_scene_destroy(scene);
}

/* ---- parallel sources ----------------------------------------------------------- */

/* A Lambertian plane under a delta source of irradiance E (a sun lamp of
 * angle 0) at zenith angle theta, nothing else: L = rho E cos(theta) / pi
 * on every sample, exactly (no random number touches a delta light); a
 * cone of the sun's size gives the same in the mean (its disc above the
 * horizon gives E cos(theta) on the plane, docs "The environment"). */
static void test_parallel_plane(void)
{
    const double rho = 0.6, irradiance = 1000.0;
    const double zeniths[3] = {0.0, 30.0, 60.0};
    for (int z = 0; z < 3; ++z) {
        for (int cone = 0; cone < 2; ++cone) {
            sunlit_material *m = it_lambert(rho, 0.0);
            sunlit_scene *scene = it_scene(&m, 1);
            it_mesh mesh = {0};
            double lo[2] = {-50.0, -50.0}, hi[2] = {50.0, 50.0};
            it_mesh_rectangle(&mesh, 2, 0.0, lo, hi, 1, 0);
            it_scene_add(scene, &mesh, NULL);
            it_mesh_free(&mesh);
            double th = zeniths[z] * IT_PI / 180.0;
            double from[3] = {sin(th) * cos(0.7), sin(th) * sin(0.7), cos(th)};
            it_sun_lamp(scene, from, irradiance, cone ? 0.533 : 0.0);
            CHECK_OK(sunlit_scene_commit(scene));
            CHECK(sunlit__scene_parallel_light_count(scene) == 1);
            double dir[3] = {0.3, 0.2, -1.0}, centre[3] = {-3.0, -2.0, 10.0};
            double u[3] = {2.0, 0.0, 0.0}, v[3] = {0.0, 2.0, 0.0};
            it_ray *rays = it_ortho_rays(centre, u, v, dir, 8, 8);
            it_pixel px[64];
            double expected = rho * irradiance * cos(th) / IT_PI;
            for (int si = 0; si < 3; ++si) {
                sunlit__integrator_params ip = it_params(4, strategies[si]);
                it_trace(scene, &ip, rays, 64, cone ? 64 : 4, 1, px, NULL);
                double worst = 0.0;
                it_stat all = {0, 0, 0};
                for (int i = 0; i < 64; ++i) {
                    it_stat_add(&all, it_mean(&px[i].y));
                    if (!cone) {
                        /* Every sample exact: max and min of the samples. */
                        double var = it_variance(&px[i].y);
                        worst = fmax(worst, fabs(it_mean(&px[i].y) / expected - 1.0));
                        worst = fmax(worst, sqrt(var) / expected);
                    }
                }
                double mean = it_mean(&all), se = it_stderr(&all);
                if (!cone) {
                    printf("  delta source at %2.0f deg, %s: L = %.6f, rho E cos / pi = %.6f, "
                           "largest relative deviation %.1e\n",
                           zeniths[z], strategy_names[si], mean, expected, worst);
                    CHECK(worst < 2e-6);
                } else if (si != 2) {
                    printf("  0.533 deg cone at %2.0f deg, %s: L = %.6f (se %.1e), expected "
                           "%.6f\n",
                           zeniths[z], strategy_names[si], mean, se, expected);
                    CHECK(fabs(mean - expected) <= MEAN_SIGMAS * se + 1e-5 * expected);
                }
            }
            free(rays);
            sunlit_scene_destroy(scene);
        }
    }
}

/* Fraction of a uniform disc of directions (radius alpha) on the lit side
 * of an edge that cuts it at signed offset t alpha from its centre. */
static double disc_fraction_beyond(double t)
{
    if (t <= -1.0)
        return 1.0;
    if (t >= 1.0)
        return 0.0;
    return (acos(t) - t * sqrt(1.0 - t * t)) / IT_PI;
}

/* A slab over a plane, its underside at height h and its top at h + d, its
 * edge along y at x = 0, the source at the zenith: a delta source's shadow
 * is a step at x = 0; a cone of half-angle alpha gives a penumbra whose
 * profile is the visible part of the disc, cut on the shadow side by the
 * underside's edge (height h) and on the lit side by the top's (h + d: a
 * ray tilted under the slab leaves through its side face), so of width
 * (2 h + d) tan(alpha), 2 h tan(alpha) for a thin slab. Direct light only,
 * no map, so the plane's radiance is exactly rho / pi times the unoccluded
 * irradiance. */
static void test_penumbra(void)
{
    const double rho = 0.5, irradiance = 100.0, h = 1.0, d = 0.2;
    for (int cone = 0; cone < 2; ++cone) {
        sunlit_material *m = it_lambert(rho, 0.0);
        sunlit_scene *scene = it_scene(&m, 1);
        it_mesh mesh = {0};
        double lo[2] = {-30.0, -30.0}, hi[2] = {30.0, 30.0};
        it_mesh_rectangle(&mesh, 2, 0.0, lo, hi, 1, 0);
        double blo[3] = {-10.0, -10.0, h}, bhi[3] = {0.0, 10.0, h + d};
        uint32_t mats[6] = {0, 0, 0, 0, 0, 0};
        it_mesh_box(&mesh, blo, bhi, 0, mats);
        it_scene_add(scene, &mesh, NULL);
        it_mesh_free(&mesh);
        const double alpha_deg = 2.0;
        double up[3] = {0.0, 0.0, 1.0};
        it_sun_lamp(scene, up, irradiance, cone ? 2.0 * alpha_deg : 0.0);
        CHECK_OK(sunlit_scene_commit(scene));
        double alpha = alpha_deg * IT_PI / 180.0, half_width = h * tan(alpha);
        double full = rho * irradiance / IT_PI;
        sunlit__integrator_params ip = it_params(0, SUNLIT__STRATEGY_MIS);
        /* Rays from the side, under the slab, to (x, 0, 0). */
        const int n = cone ? 13 : 2;
        it_ray rays[13];
        double xs[13];
        for (int i = 0; i < n; ++i) {
            /* From 1.1 h tan(alpha) inside the shadow to 1.1 (h + d) tan(alpha)
             * outside it. */
            double f = 2.2 * i / (n - 1) - 1.1;
            xs[i] = cone ? half_width * f * (f > 0.0 ? (h + d) / h : 1.0) : (i ? 1e-4 : -1e-4);
            float o[3] = {(float)xs[i], -20.0f, 0.5f};
            float d[3] = {0.0f, 20.0f, -0.5f};
            float dn = sqrtf(d[1] * d[1] + d[2] * d[2]);
            for (int k = 0; k < 3; ++k) {
                rays[i].origin[k] = o[k];
                rays[i].direction[k] = d[k] / dn;
            }
        }
        it_pixel px[13];
        it_trace(scene, &ip, rays, n, cone ? 2048 : 8, 23, px, NULL);
        if (!cone) {
            printf("  delta shadow edge: L(-1e-4) = %.6g, L(+1e-4) = %.6g (full %.6g)\n",
                   it_mean(&px[0].y), it_mean(&px[1].y), full);
            CHECK(px[0].y.sum2 == 0.0);
            CHECK_REL(px[1].y.sum / px[1].y.n, full, 1e-6);
            CHECK(it_variance(&px[1].y) < 1e-10 * full * full);
        } else {
            int bad = 0;
            for (int i = 0; i < n; ++i) {
                double t = -atan(xs[i] / (xs[i] > 0.0 ? h + d : h)) / alpha;
                double expected = full * disc_fraction_beyond(t);
                double mean = it_mean(&px[i].y), se = it_stderr(&px[i].y);
                printf("  penumbra x / (h tan a) = %+.3f: L / L_full = %.4f, disc %.4f "
                       "(se %.4f)\n",
                       xs[i] / half_width, mean / full, expected / full, se / full);
                /* 2e-3: the cone's cosines over a plane (cos 2 deg) and the
                 * small-angle disc. */
                bad += fabs(mean - expected) > PIXEL_SIGMAS * se + 2e-3 * full;
            }
            CHECK(bad == 0);
            /* Outside the penumbra: fully lit (every sample) and black. */
            CHECK(px[0].y.sum == 0.0);
            CHECK(fabs(it_mean(&px[n - 1].y) / full - 1.0) < 1e-3);
            CHECK(it_stderr(&px[n - 1].y) < 1e-4 * full);
        }
        sunlit_scene_destroy(scene);
    }
}

/* ---- MIS -------------------------------------------------------------------------- */

/* A scene with every kind of light that two strategies can reach: a map
 * with a bright disc, a cone sun lamp, an area lamp; a Lambertian plane,
 * a Lambertian sphere and a glossy sphere. */
static sunlit_scene *mis_scene(sunlit_environment **env_out, sunlit_image **map_out)
{
    sunlit_material *mats[3] = {it_lambert(0.5, 0.0), it_lambert(0.8, 0.0),
                                it_conductor(0.05, 0.9)};
    sunlit_scene *scene = it_scene(mats, 3);
    it_mesh mesh = {0};
    double lo[2] = {-20.0, -20.0}, hi[2] = {20.0, 20.0};
    it_mesh_rectangle(&mesh, 2, 0.0, lo, hi, 1, 0);
    double c1[3] = {-1.2, 0.0, 1.0}, c2[3] = {1.2, 0.0, 1.0};
    it_mesh_sphere(&mesh, c1, 1.0, 16, 32, 0, 1);
    it_mesh_sphere(&mesh, c2, 1.0, 16, 32, 0, 2);
    it_scene_add(scene, &mesh, NULL);
    it_mesh_free(&mesh);

    sunlit_image *map = NULL;
    CHECK_OK(sunlit_image_create(128, 64, NULL, &map));
    float *p = sunlit_image_pixels_mutable(map);
    double disc[3] = {cos(50 * IT_PI / 180) * cos(2.0), cos(50 * IT_PI / 180) * sin(2.0),
                      sin(50 * IT_PI / 180)};
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 128; ++x) {
            double d[3];
            sunlit_equirect_direction((x + 0.5) / 128, (y + 0.5) / 64, d);
            double c = d[0] * disc[0] + d[1] * disc[1] + d[2] * disc[2];
            float l = d[2] > 0.0 ? 0.5f : 0.1f;
            if (c > cos(8.0 * IT_PI / 180.0))
                l = 60.0f;
            for (int k = 0; k < 3; ++k)
                p[3 * (y * 128 + x) + k] = l;
        }
    sunlit_environment *env = it_environment(map, NULL, 1, 1.0);
    CHECK_OK(sunlit_scene_set_environment(scene, env));
    double from[3] = {0.5, -0.5, 0.7071};
    it_sun_lamp(scene, from, 20.0, 6.0);

    sunlit_lamp_params lp;
    sunlit_lamp_params_init(&lp);
    lp.type = SUNLIT_LAMP_AREA_RECTANGLE;
    /* At (0, -2, 3), emitting downwards (its -Z is the world's -Z). */
    double t[16] = {1, 0, 0, 0, 0, 1, 0, -2, 0, 0, 1, 3, 0, 0, 0, 1};
    memcpy(lp.lamp_to_world, t, sizeof t);
    lp.color_rgb[0] = lp.color_rgb[1] = lp.color_rgb[2] = 1.0;
    lp.power = 60.0;
    lp.size_x = lp.size_y = 1.0;
    int id = -1;
    CHECK_OK(sunlit_scene_add_lamp(scene, &lp, &id));
    CHECK_OK(sunlit_scene_commit(scene));
    *env_out = env;
    *map_out = map;
    return scene;
}

/* Direct light only (max_bounces 0): every estimate then has a finite,
 * well-estimated variance. With more bounces the plane shows caustics of
 * the glossy sphere (plane -> sphere -> cone), paths every strategy finds
 * rarely, whose sample variances say more about luck than about the
 * estimators. Multiple bounces under MIS are checked by the enclosures. */
static void test_mis(void)
{
    sunlit_environment *env;
    sunlit_image *map;
    sunlit_scene *scene = mis_scene(&env, &map);
    double eye[3] = {0.0, -7.0, 3.0}, target[3] = {0.0, 0.0, 0.8};
    const int nx = 20, ny = 12, count = nx * ny;
    it_ray *rays = it_pinhole_rays(eye, target, 50.0, nx, ny);
    it_pixel *px = calloc(count, sizeof *px);
    double means[3], ses[3], variance[3];
    const int spp[3] = {128, 128, 512};
    for (int si = 0; si < 3; ++si) {
        sunlit__integrator_params ip = it_params(0, strategies[si]);
        it_trace(scene, &ip, rays, count, spp[si], 31 + si, px, NULL);
        double sum = 0.0, var = 0.0, var_mean = 0.0;
        for (int i = 0; i < count; ++i) {
            sum += it_mean(&px[i].y);
            var += it_variance(&px[i].y);
            var_mean += it_variance(&px[i].y) / px[i].y.n;
        }
        means[si] = sum / count;
        ses[si] = sqrt(var_mean) / count;
        variance[si] = var / count; /* mean per-sample variance over pixels */
        printf("  MIS scene, %s: image mean %.5f (se %.1e), per-sample variance %.4g\n",
               strategy_names[si], means[si], ses[si], variance[si]);
    }
    for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b)
            CHECK(fabs(means[a] - means[b]) <=
                  MEAN_SIGMAS * sqrt(ses[a] * ses[a] + ses[b] * ses[b]));
    CHECK(variance[0] <= fmin(variance[1], variance[2]));
    free(px);
    free(rays);
    sunlit_scene_destroy(scene);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(map);
}

/* ---- robustness ------------------------------------------------------------------- */

/* A plane, a box on it and a sphere above, at scale s and shifted by 100 s
 * from the origin, lit by a delta sun and a uniform map. */
static sunlit_scene *scaled_scene(double s, sunlit_environment *env, int smooth)
{
    sunlit_material *mats[2] = {it_lambert(0.5, 0.0), it_lambert(0.8, 0.0)};
    sunlit_scene *scene = it_scene(mats, 2);
    double lo[2] = {-10.0, -10.0}, hi[2] = {10.0, 10.0};
    double blo[3] = {-2.0, -1.0, 0.0}, bhi[3] = {-0.5, 1.0, 1.5};
    uint32_t mats6[6] = {1, 1, 1, 1, 1, 1};
    double c[3] = {1.5, 0.0, 1.2};
    double shift = 100.0 * s;
    double t[16] = {s, 0, 0, shift, 0, s, 0, shift, 0, 0, s, 0, 0, 0, 0, 1};
    it_mesh all = {0};
    it_mesh_rectangle(&all, 2, 0.0, lo, hi, 1, 0);
    it_mesh_box(&all, blo, bhi, 0, mats6);
    it_mesh_sphere(&all, c, 1.0, 10, 20, smooth, 1);
    it_scene_add(scene, &all, t);
    it_mesh_free(&all);
    if (env)
        CHECK_OK(sunlit_scene_set_environment(scene, env));
    double from[3] = {0.3, -0.4, 0.866};
    double n = sqrt(from[0] * from[0] + from[1] * from[1] + from[2] * from[2]);
    for (int k = 0; k < 3; ++k)
        from[k] /= n;
    it_sun_lamp(scene, from, 50.0, 0.0);
    CHECK_OK(sunlit_scene_commit(scene));
    return scene;
}

static void scale_rays(double s, it_ray *rays, const it_ray *unit, int count)
{
    for (int i = 0; i < count; ++i)
        for (int k = 0; k < 3; ++k) {
            rays[i].origin[k] = (float)(s * unit[i].origin[k] + (k < 2 ? 100.0 * s : 0.0));
            rays[i].direction[k] = unit[i].direction[k];
        }
}

static void test_scales(void)
{
    sunlit_image *map = NULL;
    CHECK_OK(sunlit_image_create(32, 16, NULL, &map));
    float *p = sunlit_image_pixels_mutable(map);
    for (int i = 0; i < 32 * 16 * 3; ++i)
        p[i] = 0.3f;
    sunlit_environment *env = it_environment(map, NULL, 1, 1.0);
    double eye[3] = {0.0, -8.0, 4.0}, target[3] = {0.0, 0.0, 0.6};
    const int nx = 24, ny = 16, count = nx * ny;
    it_ray *unit = it_pinhole_rays(eye, target, 60.0, nx, ny);
    it_ray *rays = malloc(count * sizeof *rays);
    it_pixel *px = calloc(count, sizeof *px);
    double *reference = calloc(count, sizeof *reference);
    const double scales[3] = {1.0, 1e-3, 1e4};
    double ref_mean = 0.0;
    for (int si = 0; si < 3; ++si) {
        double s = scales[si];
        sunlit_scene *scene = scaled_scene(s, env, 0);
        scale_rays(s, rays, unit, count);
        sunlit__integrator_params ip = it_params(4, SUNLIT__STRATEGY_MIS);
        it_trace(scene, &ip, rays, count, 16, 41, px, NULL);
        int differ = 0;
        double mean = 0.0, var = 0.0;
        for (int i = 0; i < count; ++i) {
            mean += it_mean(&px[i].y) / count;
            var += it_variance(&px[i].y) / px[i].y.n / ((double)count * count);
            if (si == 0)
                reference[i] = it_mean(&px[i].y);
            else
                differ += fabs(it_mean(&px[i].y) - reference[i]) > 1e-3 * reference[i] + 1e-6;
        }
        if (si == 0)
            ref_mean = mean;
        printf("  scale %g: image mean %.6f, %d of %d pixels differ from scale 1 by > 1e-3\n", s,
               mean, differ, count);
        if (si > 0) {
            /* The same random numbers on the same geometry: nearly every
             * pixel the same; a path may differ where float rounding moves a
             * hit across an edge. */
            CHECK(differ <= count / 50);
            CHECK(fabs(mean - ref_mean) <= MEAN_SIGMAS * sqrt(2.0 * var));
        }
        sunlit_scene_destroy(scene);

        /* Acne: direct sun only, no map: every sample on the open plane
         * (away from the box's shadow and the sphere) is rho E cos / pi
         * exactly; a self-shadowed one would be 0. */
        scene = scaled_scene(s, NULL, 0);
        const int na = 64;
        it_ray acne[64];
        for (int i = 0; i < na; ++i) {
            double x = 3.0 + 5.0 * (i % 8) / 8.0, y = -8.0 + 5.0 * (i / 8) / 8.0;
            acne[i].origin[0] = (float)(s * x + 100.0 * s);
            acne[i].origin[1] = (float)(s * y + 100.0 * s);
            acne[i].origin[2] = (float)(s * 5.0);
            acne[i].direction[0] = 0.0f;
            acne[i].direction[1] = 0.0f;
            acne[i].direction[2] = -1.0f;
        }
        it_pixel apx[64];
        sunlit__integrator_params direct = it_params(0, SUNLIT__STRATEGY_MIS);
        it_trace(scene, &direct, acne, na, 8, 3, apx, NULL);
        double cos_sun = 0.866 / sqrt(0.3 * 0.3 + 0.4 * 0.4 + 0.866 * 0.866);
        double expected = 0.5 * 50.0 * cos_sun / IT_PI;
        int acned = 0;
        for (int i = 0; i < na; ++i)
            acned += fabs(apx[i].y.sum / apx[i].y.n - expected) > 2e-6 * expected ||
                     it_variance(&apx[i].y) > 1e-10 * expected * expected;
        printf("  scale %g: %d of %d lit plane points off rho E cos / pi (%.6g; first %.6g)\n", s,
               acned, na, expected, apx[0].y.sum / apx[0].y.n);
        CHECK(acned == 0);

        /* Leaks: a camera inside the closed box sees black, whatever
         * lights the outside. */
        it_ray inside[16];
        for (int i = 0; i < 16; ++i) {
            double d[3] = {cos(0.4 * i), sin(0.4 * i), 0.6 * cos(1.3 * i)};
            double dn = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            double o[3] = {-1.25, 0.0, 0.75};
            for (int k = 0; k < 3; ++k) {
                inside[i].origin[k] = (float)(s * o[k] + (k < 2 ? 100.0 * s : 0.0));
                inside[i].direction[k] = (float)(d[k] / dn);
            }
        }
        sunlit_scene_destroy(scene);
        scene = scaled_scene(s, env, 0);
        it_pixel ipx[16];
        it_trace(scene, &ip, inside, 16, 16, 5, ipx, NULL);
        double leak = 0.0;
        for (int i = 0; i < 16; ++i)
            leak += ipx[i].y.sum;
        printf("  scale %g: light inside the closed box %.3g\n", s, leak);
        CHECK(leak == 0.0);
        sunlit_scene_destroy(scene);
    }
    free(reference);
    free(px);
    free(rays);
    free(unit);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(map);
}

/* Smooth shading must not light a face from behind: on a coarse sphere
 * with radial normals, points whose geometric normal faces away from a
 * delta sun get no direct light (no map, direct light only), even where
 * the interpolated normal leans towards the sun; and every point facing
 * it geometrically and by its shading normal is lit. */
static void test_shading_normals(void)
{
    sunlit_material *m = it_lambert(0.9, 0.0);
    sunlit_scene *scene = it_scene(&m, 1);
    it_mesh mesh = {0};
    double c[3] = {0.0, 0.0, 0.0};
    it_mesh_sphere(&mesh, c, 1.0, 6, 8, 1, 0);
    it_scene_add(scene, &mesh, NULL);
    it_mesh_free(&mesh);
    double from[3] = {1.0, 0.0, 0.0};
    it_sun_lamp(scene, from, 10.0, 0.0);
    CHECK_OK(sunlit_scene_commit(scene));
    /* Look at the terminator from the side (+y). */
    double dir[3] = {0.0, -1.0, 0.0}, centre[3] = {0.0, 5.0, 0.0};
    double u[3] = {1.1, 0.0, 0.0}, v[3] = {0.0, 0.0, 1.1};
    const int n = 32;
    it_ray *rays = it_ortho_rays(centre, u, v, dir, n, n);
    it_pixel *px = calloc(n * n, sizeof *px);
    sunlit__integrator_params ip = it_params(0, SUNLIT__STRATEGY_MIS);
    it_trace(scene, &ip, rays, n * n, 2, 1, px, NULL);
    int behind = 0, leaked = 0, front = 0, dark_front = 0;
    for (int i = 0; i < n * n; ++i) {
        sunlit__hit hit;
        if (!sunlit__scene_intersect(scene, rays[i].origin, rays[i].direction, 0.0f, INFINITY,
                                     &hit))
            continue;
        float gs = hit.geometric_normal[0], ss = hit.shading_normal[0];
        if (gs < 0.0f) {
            ++behind;
            leaked += px[i].y.sum > 0.0;
        } else if (gs > 0.05f && ss > 0.05f) {
            ++front;
            dark_front += !(px[i].y.sum > 0.0);
        }
    }
    printf("  smooth normals: %d points facing away from the sun, %d lit; %d facing it, %d dark\n",
           behind, leaked, front, dark_front);
    CHECK(behind > 50 && front > 50);
    CHECK(leaked == 0);
    CHECK(dark_front == 0);
    free(px);
    free(rays);
    sunlit_scene_destroy(scene);
}

/* ---- what delta bounces and camera rays see --------------------------------------- */

/* A mirror (F = 1) shows what the camera sees: the original map, its sun
 * included, even when the extraction moved the sun into a parallel light
 * (which the mirror must then not add again), and a sun lamp's disc (which
 * the map does not hold); a camera ray looking straight at a sun lamp sees
 * the map only (Cycles' default). */
static void test_mirror_views(void)
{
    sunlit_sky_render_params sp;
    sunlit_sky_render_params_init(&sp);
    sp.width = 256;
    sp.supersampling = 1;
    sp.sun_elevation_deg = 35.0;
    sunlit_image *sky = NULL;
    CHECK_OK(sunlit_sky_render(&sp, &sky, NULL, NULL));
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(sky, NULL, &ex));
    sunlit_environment *env = it_environment(sky, ex, 1, 1.0);
    CHECK(env && env->light_count >= 1 && env->changed_count > 0);
    if (!env || env->light_count < 1) {
        sunlit_environment_destroy(env);
        sunlit_extraction_destroy(ex);
        sunlit_image_destroy(sky);
        return;
    }
    sunlit_material *mirror = it_conductor(0.0, 1.0);
    sunlit_scene *scene = it_scene(&mirror, 1);
    it_mesh mesh = {0};
    double lo[2] = {-100.0, -100.0}, hi[2] = {100.0, 100.0};
    it_mesh_rectangle(&mesh, 2, 0.0, lo, hi, 1, 0);
    it_scene_add(scene, &mesh, NULL);
    it_mesh_free(&mesh);
    CHECK_OK(sunlit_scene_set_environment(scene, env));
    /* A sun lamp elsewhere in the sky: 4 deg across, irradiance 50. */
    double lamp_from[3] = {0.0, 0.6, 0.8};
    it_sun_lamp(scene, lamp_from, 50.0, 4.0);
    CHECK_OK(sunlit_scene_commit(scene));

    const sunlit__environment_light *sun = &env->lights[0];
    double targets[3][3] = {
        {sun->direction[0], sun->direction[1], sun->direction[2]}, /* the sun's disc */
        {0.0, 0.6, 0.8},                                           /* the lamp's */
        {0.5, -0.3, 0.81}};                                        /* sky */
    for (int t = 0; t < 3; ++t) {
        double n = sqrt(targets[t][0] * targets[t][0] + targets[t][1] * targets[t][1] +
                        targets[t][2] * targets[t][2]);
        it_ray ray;
        for (int k = 0; k < 3; ++k) {
            double r = targets[t][k] / n;
            ray.direction[k] = (float)(k == 2 ? -r : r);
            ray.origin[k] = (float)(-10.0 * (k == 2 ? -r : r));
        }
        it_pixel px;
        for (int b = 0; b < 2; ++b) {
            sunlit__integrator_params ip = it_params(b ? 6 : 0, SUNLIT__STRATEGY_MIS);
            it_trace(scene, &ip, &ray, 1, 4, 3, &px, NULL);
            float r[3] = {ray.direction[0], ray.direction[1], -ray.direction[2]}, rgb[3];
            sunlit__environment_eval_f(env, r, 1, rgb);
            double expected = sunlit__luminance_f(rgb);
            if (t == 1)
                expected += 50.0 / (IT_PI * pow(sin(2.0 * IT_PI / 180.0), 2.0));
            double got = it_mean(&px.y);
            printf("  mirror towards %s, max_bounces %d: L = %.6g, expected %.6g "
                   "(background %.3g, parallel %.3g)\n",
                   t == 0 ? "the map's sun" : t == 1 ? "the sun lamp" : "the sky", b ? 6 : 0,
                   got, expected, px.by_source[SUNLIT__SOURCE_BACKGROUND] / px.y.n,
                   px.by_source[SUNLIT__SOURCE_PARALLEL] / px.y.n);
            CHECK_REL(got, expected, 1e-4);
            CHECK(it_variance(&px.y) <= 1e-10 * got * got);
            if (t == 0)
                CHECK(px.by_source[SUNLIT__SOURCE_PARALLEL] == 0.0);
        }
        /* Straight at the lamp from the camera: the map only. */
        if (t == 1) {
            it_ray up = {{0.0f, 0.0f, 1.0f}, {0.0f, 0.6f, 0.8f}};
            sunlit__integrator_params ip = it_params(2, SUNLIT__STRATEGY_MIS);
            it_trace(scene, &ip, &up, 1, 2, 3, &px, NULL);
            float rgb[3];
            sunlit__environment_eval_f(env, up.direction, 1, rgb);
            CHECK_REL(it_mean(&px.y), sunlit__luminance_f(rgb), 1e-6);
            CHECK(px.covered == 0.0 && px.alpha == 1.0); /* an opaque film's sky */
        }
    }
    sunlit_scene_destroy(scene);
    sunlit_environment_destroy(env);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(sky);
}

/* An area lamp seen by camera rays: the radiance the scene gives its
 * emitting side when visible_to_camera is set (the lamp's own convention,
 * lamps.c), booked as a lamp; nothing otherwise, nor from behind. */
static void test_visible_lamp(void)
{
    for (int visible = 0; visible < 2; ++visible) {
        sunlit_material *m = it_lambert(0.5, 0.0);
        sunlit_scene *scene = it_scene(&m, 1);
        sunlit_lamp_params lp;
        sunlit_lamp_params_init(&lp);
        lp.type = SUNLIT_LAMP_AREA_RECTANGLE;
        double t[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 3, 0, 0, 0, 1};
        memcpy(lp.lamp_to_world, t, sizeof t);
        lp.color_rgb[0] = lp.color_rgb[1] = lp.color_rgb[2] = 1.0;
        lp.power = 40.0;
        lp.size_x = 2.0;
        lp.size_y = 0.5;
        lp.visible_to_camera = visible;
        int id = -1;
        CHECK_OK(sunlit_scene_add_lamp(scene, &lp, &id));
        CHECK_OK(sunlit_scene_commit(scene));
        it_ray rays[2] = {{{0.1f, 0.1f, 0.0f}, {0.0f, 0.0f, 1.0f}},   /* from below */
                          {{0.1f, 0.1f, 6.0f}, {0.0f, 0.0f, -1.0f}}}; /* from above */
        it_pixel px[2];
        sunlit__integrator_params ip = it_params(2, SUNLIT__STRATEGY_MIS);
        it_trace(scene, &ip, rays, 2, 2, 1, px, NULL);
        float lt, le[3] = {0.0f, 0.0f, 0.0f}, pdf;
        int group;
        int seen = sunlit__scene_intersect_lamps(scene, rays[0].origin, rays[0].direction,
                                                 INFINITY, SUNLIT__RAY_KIND_ANY, rays[0].origin,
                                                 NULL, 1, &lt, le, &pdf, &group);
        double expected = visible ? sunlit__luminance_f(le) : 0.0;
        printf("  area lamp, visible_to_camera %d: from its front %.6g (the lamp's radiance "
               "%.6g), from behind %.3g\n",
               visible, it_mean(&px[0].y), sunlit__luminance_f(le), it_mean(&px[1].y));
        CHECK(seen && sunlit__luminance_f(le) > 0.0);
        CHECK(fabs(it_mean(&px[0].y) - expected) <= 1e-5 * sunlit__luminance_f(le));
        CHECK(px[1].y.sum == 0.0);
        CHECK(fabs(px[0].by_source[SUNLIT__SOURCE_LAMPS] - px[0].y.sum) <= 1e-5 * px[0].y.sum);
        sunlit_scene_destroy(scene);
    }
}

/* A map whose radiance overflows float once its strength is applied
 * (3e38 x 100): every estimate is dropped rather than returned as Inf or
 * NaN, and its books stay consistent (all zero). */
static void test_non_finite(void)
{
    sunlit_image *map = NULL;
    CHECK_OK(sunlit_image_create(8, 4, NULL, &map));
    float *p = sunlit_image_pixels_mutable(map);
    for (int i = 0; i < 8 * 4 * 3; ++i)
        p[i] = 3e38f;
    sunlit_environment *env = it_environment(map, NULL, 1, 100.0);
    sunlit_material *m = it_lambert(0.5, 0.0);
    sunlit_scene *scene = it_scene(&m, 1);
    it_mesh mesh = {0};
    double c[3] = {0.0, 0.0, 0.0};
    it_mesh_sphere(&mesh, c, 1.0, 8, 16, 0, 0);
    it_scene_add(scene, &mesh, NULL);
    it_mesh_free(&mesh);
    CHECK_OK(sunlit_scene_set_environment(scene, env));
    CHECK_OK(sunlit_scene_commit(scene));
    it_ray rays[2] = {{{0.0f, -5.0f, 0.0f}, {0.0f, 1.0f, 0.0f}},  /* the sphere */
                      {{0.0f, -5.0f, 0.0f}, {0.0f, -1.0f, 0.0f}}}; /* the sky */
    int bad = 0;
    for (int si = 0; si < 3; ++si) {
        sunlit__integrator_params ip = it_params(4, strategies[si]);
        for (int i = 0; i < 2; ++i)
            for (int s = 0; s < 16; ++s) {
                sunlit__sampler sampler;
                sunlit__sampler_start_kind(&sampler, it_sampler, (uint32_t)i, 0, (uint32_t)s, 5);
                sunlit__integrator_thread th = {0, 0, NULL};
                sunlit__path_result r;
                sunlit__integrate(scene, &ip, rays[i].origin, rays[i].direction, 0.0f,
                                  INFINITY, &sampler, &th, &r);
                double books = 0.0;
                for (int k = 0; k < SUNLIT__SOURCE_KINDS; ++k)
                    books += r.energy_by_source[k];
                bad += !isfinite(r.radiance[0] + r.radiance[1] + r.radiance[2]) ||
                       r.radiance[0] < 0.0f || !isfinite(books) ||
                       fabs(books - sunlit__luminance_f(r.radiance)) >
                           1e-5 * sunlit__luminance_f(r.radiance);
            }
    }
    printf("  overflowing map: %d non-finite or inconsistent estimates of 96\n", bad);
    CHECK(bad == 0);
    sunlit_scene_destroy(scene);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(map);
}

/* ---- ray recording and determinism --------------------------------------------- */

static void test_record(void)
{
    sunlit_environment *env;
    sunlit_image *map;
    sunlit_scene *scene = mis_scene(&env, &map);
    double eye[3] = {0.0, -7.0, 3.0}, target[3] = {0.0, 0.0, 0.8};
    it_ray *rays = it_pinhole_rays(eye, target, 50.0, 8, 8);
    sunlit__ray_record record;
    CHECK_OK(sunlit__ray_record_init(&record, 200000));
    sunlit__integrator_thread thread = {0, 0, &record};
    it_pixel px[64], again[64];
    sunlit__integrator_params ip = it_params(6, SUNLIT__STRATEGY_MIS);
    it_trace(scene, &ip, rays, 64, 16, 77, px, &thread);
    printf("  record: %lld intersection and %lld occlusion rays, %zu stored, %lld dropped\n",
           (long long)thread.intersection_rays, (long long)thread.occlusion_rays, record.count,
           (long long)record.dropped);
    CHECK(record.dropped == 0);
    CHECK((int64_t)record.count == thread.intersection_rays + thread.occlusion_rays);
    /* Raw Embree on each stored ray finds what the scene's own calls find. */
    int mismatches = 0;
    int64_t scene_hits = 0;
    for (size_t i = 0; i < record.count; ++i) {
        const sunlit__recorded_ray *r = &record.rays[i];
        sunlit__hit hit;
        int h = r->kind == SUNLIT__RAY_OCCLUDED
                    ? sunlit__scene_occluded(scene, r->origin, r->direction, r->t_min, r->t_max)
                    : sunlit__scene_intersect(scene, r->origin, r->direction, r->t_min,
                                              r->t_max, &hit);
        sunlit__ray_record one = {(sunlit__recorded_ray *)r, 1, 1, 0};
        mismatches += (sunlit__ray_record_replay(sunlit__scene_embree(scene), &one) != 0) != h;
        scene_hits += h;
    }
    int64_t replay_hits = sunlit__ray_record_replay(sunlit__scene_embree(scene), &record);
    printf("  replay: %lld hits, the scene's calls %lld, %d rays disagree\n",
           (long long)replay_hits, (long long)scene_hits, mismatches);
    CHECK(mismatches == 0);
    CHECK(replay_hits == scene_hits);
    /* A full record drops and counts. */
    sunlit__ray_record small;
    CHECK_OK(sunlit__ray_record_init(&small, 10));
    sunlit__integrator_thread t2 = {0, 0, &small};
    it_trace(scene, &ip, rays, 4, 4, 77, again, &t2);
    CHECK(small.count == 10);
    CHECK(small.dropped == t2.intersection_rays + t2.occlusion_rays - 10);
    sunlit__ray_record_free(&small);
    /* The same seed gives the same paths, recorded or not. */
    it_trace(scene, &ip, rays, 64, 16, 77, again, NULL);
    int same = 1;
    for (int i = 0; i < 64; ++i)
        same &= px[i].y.sum == again[i].y.sum && px[i].y.sum2 == again[i].y.sum2;
    CHECK(same);
    sunlit__ray_record_free(&record);
    free(rays);
    sunlit_scene_destroy(scene);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(map);
}

int main(int argc, char **argv)
{
    /* --sobol: every estimator again with the Sobol sampler. */
    if (argc > 1 && strcmp(argv[1], "--sobol") == 0) {
        it_sampler = SUNLIT__SAMPLER_SOBOL;
        printf("sampler: sobol\n");
    }
    test_furnace_lambert();
    test_furnace_conductor();
    test_enclosure_uniform();
    test_enclosure_patch();
    test_parallel_plane();
    test_penumbra();
    test_mis();
    test_scales();
    test_shading_normals();
    test_mirror_views();
    test_visible_lamp();
    test_non_finite();
    test_record();
    return check_report("test_integrator");
}
