/*
 * ray_record.h — the rays one integrator thread traced, kept for the
 * throughput benchmark (internal).
 *
 * The benchmark's question is how much the integrator costs beyond the
 * rays themselves: it renders with a record attached to every pool thread,
 * then replays each thread's rays through raw rtcIntersect1 / rtcOccluded1
 * on the same scene and the same threads, in the same run, and divides the
 * two rates (issue "Speed and memory", throughput). A record holds a fixed
 * capacity chosen by the caller; rays past it are counted, not stored, so
 * recording never allocates while a render runs.
 */
#ifndef SUNLIT_RENDER_RAY_RECORD_H
#define SUNLIT_RENDER_RAY_RECORD_H

#include "../core/core.h"

#include <embree3/rtcore.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum sunlit__ray_kind {
    SUNLIT__RAY_INTERSECT = 0, /* closest hit (camera and BSDF rays) */
    SUNLIT__RAY_OCCLUDED = 1   /* any hit (shadow rays) */
} sunlit__ray_kind;

typedef struct sunlit__recorded_ray {
    float origin[3];
    float direction[3];
    float t_min, t_max;
    int kind; /* sunlit__ray_kind */
} sunlit__recorded_ray;

typedef struct sunlit__ray_record sunlit__ray_record;
struct sunlit__ray_record {
    sunlit__recorded_ray *rays;
    size_t count;     /* stored */
    size_t capacity;
    int64_t dropped;  /* traced after the record was full */
};

/* An empty record for up to `capacity` rays (SUNLIT_ERROR_OUT_OF_MEMORY with
 * a message, or SUNLIT_OK). */
sunlit_status sunlit__ray_record_init(sunlit__ray_record *record, size_t capacity);
void sunlit__ray_record_free(sunlit__ray_record *record);
/* Forget the stored rays, keep the storage. */
void sunlit__ray_record_clear(sunlit__ray_record *record);

/* Append one ray (the integrator's calls; never allocates). */
static inline void sunlit__ray_record_add(sunlit__ray_record *record, const float origin[3],
                                          const float direction[3], float t_min, float t_max,
                                          sunlit__ray_kind kind)
{
    if (record->count >= record->capacity) {
        ++record->dropped;
        return;
    }
    sunlit__recorded_ray *r = &record->rays[record->count++];
    for (int k = 0; k < 3; ++k) {
        r->origin[k] = origin[k];
        r->direction[k] = direction[k];
    }
    r->t_min = t_min;
    r->t_max = t_max;
    r->kind = (int)kind;
}

/* Trace every stored ray of `record` through rtcIntersect1 (kind
 * INTERSECT) or rtcOccluded1 (OCCLUDED) on `scene`, in order, on the
 * calling thread. Returns the number of rays that hit something (so the
 * work cannot be optimised away, and a caller can check that the replay
 * saw the integrator's scene). */
int64_t sunlit__ray_record_replay(RTCScene scene, const sunlit__ray_record *record);

#ifdef __cplusplus
}
#endif

#endif
