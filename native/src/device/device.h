/*
 * device.h — the device handle's layout and what other modules (sky,
 * tracer) use of it: its pool, its Embree device and its error record.
 * Internal.
 */
#ifndef SUNLIT_DEVICE_H
#define SUNLIT_DEVICE_H

#include "../core/core.h"
#include "../core/thread_pool.h"

#include <embree3/rtcore.h>
#include <pthread.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SUNLIT__DEVICE_MESSAGE_SIZE 1024

struct sunlit_device {
    int thread_count;
    sunlit__pool *pool;
    pthread_mutex_t lock;   /* guards rtc creation and the error record */
    RTCDevice rtc;          /* NULL until first needed */
    atomic_int has_rtc;
    sunlit_status last_status;
    char last_error[SUNLIT__DEVICE_MESSAGE_SIZE];
    /* Bytes Embree holds on this device, from its memory monitor
     * (rtcSetDeviceMemoryMonitorFunction): what scenes report as
     * embree_bytes. */
    atomic_llong embree_bytes;
    /* Serialises scene commits on the device, so that the change of
     * embree_bytes over one commit is that commit's. */
    pthread_mutex_t build_lock;
};

/* The pool a call on `device` runs on: the device's, or the process's
 * default pool for NULL (NULL with the last error set if that cannot be
 * made). */
sunlit__pool *sunlit__device_pool(sunlit_device *device);

/* Copy this thread's last error (set by the failure that returned
 * `status`) onto the device as its last error, and return `status`: the
 * tail of a failing call on a device, `return sunlit__device_record(d, s)`.
 * SUNLIT_OK and a NULL device record nothing. */
sunlit_status sunlit__device_record(sunlit_device *device, sunlit_status status);

/* sunlit__pool_parallel_for on the device's pool (the default pool for
 * NULL), a failure recorded on the device as well as on the caller's
 * thread: what a render's workers use, so that an error raised on a worker
 * reaches the device's owner. */
sunlit_status sunlit__device_parallel_for(sunlit_device *device, int64_t n, int64_t chunk,
                                          sunlit__chunk_fn fn, void *context,
                                          const sunlit__cancel_flag *cancel);

/* The device's Embree device, created on first use (thread-safe). */
sunlit_status sunlit__device_embree(sunlit_device *device, RTCDevice *out);

/* The library's default device (thread count 0: one per online
 * processor), made on first use and kept for the life of the process:
 * what a scene created on a NULL device belongs to. NULL with the last
 * error set if it cannot be made. Thread-safe. */
sunlit_device *sunlit__device_default(void);

/* Bytes Embree holds on the device now (its memory monitor). */
int64_t sunlit__device_embree_bytes(const sunlit_device *device);

#ifdef __cplusplus
}
#endif

#endif
