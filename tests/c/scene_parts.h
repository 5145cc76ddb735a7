/*
 * scene_parts.h — the small pieces some render tests build their scenes of
 * (public API only): a material from its parameters, a Lambert, a quad
 * instance, a sun lamp off the zenith. Each CHECKs what it calls.
 */
#ifndef SUNLIT_TEST_SCENE_PARTS_H
#define SUNLIT_TEST_SCENE_PARTS_H

#include "check.h"
#include "sunlit.h"

#include <math.h>
#include <string.h>

static const double parts_identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

static inline sunlit_material *parts_material(sunlit_material_params *p)
{
    sunlit_material *m = NULL;
    CHECK_OK(sunlit_material_create(p, &m));
    return m;
}

static inline sunlit_material *parts_lambert(double albedo)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_LAMBERT;
    p.color_rgb[0] = p.color_rgb[1] = p.color_rgb[2] = albedo;
    return parts_material(&p);
}

/* An instance of the quad of `corners` (four points, counter-clockwise seen
 * from its front) of material index `material`; its id, or -1. */
static inline int parts_add_quad(sunlit_scene *scene, const float corners[12], int material)
{
    const uint32_t indices[6] = {0, 1, 2, 0, 2, 3};
    sunlit_mesh_params p;
    sunlit_mesh_params_init(&p);
    p.vertex_count = 4;
    p.positions = corners;
    p.triangle_count = 2;
    p.indices = indices;
    p.material = material;
    int mesh = -1, instance = -1;
    CHECK_OK(sunlit_scene_add_mesh(scene, &p, &mesh));
    if (mesh >= 0)
        CHECK_OK(sunlit_scene_add_instance(scene, mesh, parts_identity, &instance));
    return instance;
}

/* A sun lamp of irradiance `power` from `theta_deg` off the zenith towards
 * -y (its +Z, towards the sun, is (0, -sin theta, cos theta)), `angle_deg`
 * across (0: a delta). */
static inline void parts_add_sun(sunlit_scene *scene, double theta_deg, double power,
                                 double angle_deg)
{
    sunlit_lamp_params lamp;
    sunlit_lamp_params_init(&lamp);
    lamp.type = SUNLIT_LAMP_SUN;
    lamp.angle_deg = angle_deg;
    lamp.power = power;
    double t = theta_deg * 3.14159265358979323846 / 180.0;
    double m[16] = {1, 0, 0, 0, 0, cos(t), -sin(t), 0, 0, sin(t), cos(t), 0, 0, 0, 0, 1};
    memcpy(lamp.lamp_to_world, m, sizeof m);
    int id;
    CHECK_OK(sunlit_scene_add_lamp(scene, &lamp, &id));
}

#endif
