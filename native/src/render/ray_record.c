/*
 * ray_record.c — storage and raw-Embree replay of an integrator thread's
 * rays (ray_record.h).
 */
#include "ray_record.h"

#include <math.h>
#include <stdlib.h>

sunlit_status sunlit__ray_record_init(sunlit__ray_record *record, size_t capacity)
{
    record->rays = NULL;
    record->count = 0;
    record->capacity = 0;
    record->dropped = 0;
    if (capacity == 0)
        return SUNLIT_OK;
    record->rays = sunlit__alloc_array(capacity, sizeof *record->rays, "ray record");
    if (!record->rays)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    record->capacity = capacity;
    return SUNLIT_OK;
}

void sunlit__ray_record_free(sunlit__ray_record *record)
{
    if (!record)
        return;
    free(record->rays);
    record->rays = NULL;
    record->count = record->capacity = 0;
    record->dropped = 0;
}

void sunlit__ray_record_clear(sunlit__ray_record *record)
{
    record->count = 0;
    record->dropped = 0;
}

static void fill_ray(struct RTCRay *ray, const sunlit__recorded_ray *r)
{
    ray->org_x = r->origin[0];
    ray->org_y = r->origin[1];
    ray->org_z = r->origin[2];
    ray->dir_x = r->direction[0];
    ray->dir_y = r->direction[1];
    ray->dir_z = r->direction[2];
    ray->tnear = r->t_min;
    ray->tfar = r->t_max;
    ray->time = 0.0f;
    ray->mask = 0xFFFFFFFFu;
    ray->id = 0;
    ray->flags = 0;
}

int64_t sunlit__ray_record_replay(RTCScene scene, const sunlit__ray_record *record)
{
    int64_t hits = 0;
    struct RTCIntersectContext context;
    for (size_t i = 0; i < record->count; ++i) {
        const sunlit__recorded_ray *r = &record->rays[i];
        rtcInitIntersectContext(&context);
        if (r->kind == SUNLIT__RAY_OCCLUDED) {
            struct RTCRay ray;
            fill_ray(&ray, r);
            rtcOccluded1(scene, &context, &ray);
            /* Embree marks an occluded ray by setting tfar to -inf. */
            hits += ray.tfar < 0.0f;
        } else {
            struct RTCRayHit rh;
            fill_ray(&rh.ray, r);
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(scene, &context, &rh);
            hits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
    }
    return hits;
}
