/*
 * device.c — the device handle: its thread pool, its lazily created Embree
 * device and the per-handle error record (sunlit.h, "devices and threads").
 */
#include "device.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void sunlit_device_params_init(sunlit_device_params *params)
{
    if (!params)
        return;
    memset(params, 0, sizeof *params);
    params->size = sizeof *params;
    params->thread_count = 0;
}

sunlit_status sunlit_device_create(const sunlit_device_params *params, sunlit_device **out)
{
    if (!out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_device_create: out is NULL");
    sunlit_device_params p;
    sunlit_device_params_init(&p);
    if (params) {
        sunlit_status status =
            sunlit__struct_in(&p, sizeof p, params, offsetof(sunlit_device_params, thread_count) +
                                                        sizeof p.thread_count,
                              "sunlit_device_params", "sunlit_device_create");
        if (status != SUNLIT_OK)
            return status;
    }
    if (p.thread_count < 0 || p.thread_count > SUNLIT__POOL_MAX_THREADS)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_device_create: thread_count %d must be 0 (one per online "
                            "processor) or 1..%d",
                            p.thread_count, SUNLIT__POOL_MAX_THREADS);
    sunlit_device *device = sunlit__calloc_array(1, sizeof *device, "sunlit_device_create");
    if (!device)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    sunlit_status status = sunlit__pool_create(p.thread_count, &device->pool);
    if (status != SUNLIT_OK) {
        free(device);
        return status;
    }
    device->thread_count = sunlit__pool_thread_count(device->pool);
    pthread_mutex_init(&device->lock, NULL);
    pthread_mutex_init(&device->build_lock, NULL);
    atomic_init(&device->has_rtc, 0);
    atomic_init(&device->embree_bytes, 0);
    device->last_status = SUNLIT_OK;
    *out = device;
    return SUNLIT_OK;
}

void sunlit_device_destroy(sunlit_device *device)
{
    if (!device)
        return;
    if (device->rtc)
        rtcReleaseDevice(device->rtc);
    sunlit__pool_destroy(device->pool);
    pthread_mutex_destroy(&device->lock);
    pthread_mutex_destroy(&device->build_lock);
    free(device);
}

int sunlit_device_thread_count(const sunlit_device *device)
{
    return device ? device->thread_count : 0;
}

const char *sunlit_device_last_error(const sunlit_device *device, sunlit_status *status)
{
    if (!device) {
        if (status)
            *status = SUNLIT_OK;
        return "";
    }
    if (status)
        *status = device->last_status;
    return device->last_error;
}

void sunlit_device_clear_error(sunlit_device *device)
{
    if (!device)
        return;
    pthread_mutex_lock(&device->lock);
    device->last_status = SUNLIT_OK;
    device->last_error[0] = '\0';
    pthread_mutex_unlock(&device->lock);
}

sunlit__pool *sunlit__device_pool(sunlit_device *device)
{
    return device ? device->pool : sunlit__pool_default();
}

static void store_error(sunlit_device *device, sunlit_status status, const char *message)
{
    pthread_mutex_lock(&device->lock);
    device->last_status = status;
    snprintf(device->last_error, sizeof device->last_error, "%s", message);
    pthread_mutex_unlock(&device->lock);
}

sunlit_status sunlit__device_record(sunlit_device *device, sunlit_status status)
{
    if (device && status != SUNLIT_OK)
        store_error(device, status, sunlit_last_error());
    return status;
}

sunlit_status sunlit__device_parallel_for(sunlit_device *device, int64_t n, int64_t chunk,
                                          sunlit__chunk_fn fn, void *context,
                                          const sunlit__cancel_flag *cancel)
{
    sunlit__pool *pool = sunlit__device_pool(device);
    if (!pool)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    return sunlit__device_record(device,
                                 sunlit__pool_parallel_for(pool, n, chunk, fn, context, cancel));
}

/* ---- Embree ----------------------------------------------------------------- */

static const char *embree_error_name(enum RTCError code)
{
    switch (code) {
    case RTC_ERROR_NONE: return "RTC_ERROR_NONE";
    case RTC_ERROR_UNKNOWN: return "RTC_ERROR_UNKNOWN";
    case RTC_ERROR_INVALID_ARGUMENT: return "RTC_ERROR_INVALID_ARGUMENT";
    case RTC_ERROR_INVALID_OPERATION: return "RTC_ERROR_INVALID_OPERATION";
    case RTC_ERROR_OUT_OF_MEMORY: return "RTC_ERROR_OUT_OF_MEMORY";
    case RTC_ERROR_UNSUPPORTED_CPU: return "RTC_ERROR_UNSUPPORTED_CPU";
    case RTC_ERROR_CANCELLED: return "RTC_ERROR_CANCELLED";
    }
    return "RTC_ERROR_?";
}

/* Embree's error codes (rtcore_device.h) as the library's statuses: a bad
 * argument or operation handed to Embree is the library's bug unless the
 * caller's data caused it, which the calling code checks first. */
static sunlit_status embree_status(enum RTCError code)
{
    switch (code) {
    case RTC_ERROR_NONE: return SUNLIT_OK;
    case RTC_ERROR_INVALID_ARGUMENT: return SUNLIT_ERROR_INVALID_ARGUMENT;
    case RTC_ERROR_OUT_OF_MEMORY: return SUNLIT_ERROR_OUT_OF_MEMORY;
    case RTC_ERROR_UNSUPPORTED_CPU: return SUNLIT_ERROR_UNSUPPORTED;
    case RTC_ERROR_CANCELLED: return SUNLIT_ERROR_CANCELLED;
    case RTC_ERROR_INVALID_OPERATION:
    case RTC_ERROR_UNKNOWN: break;
    }
    return SUNLIT_ERROR_INTERNAL;
}

/* rtcSetDeviceErrorFunction's callback: runs on whichever thread made the
 * failing rtc call. Records the error on that thread and on the device;
 * never prints. */
static void embree_error(void *user, enum RTCError code, const char *text)
{
    sunlit_device *device = user;
    sunlit_status status = embree_status(code);
    sunlit__fail(status, "Embree: %s: %s", embree_error_name(code), text ? text : "");
    store_error(device, status, sunlit_last_error());
}

/* rtcSetDeviceMemoryMonitorFunction's callback: Embree reports every
 * allocation (bytes > 0) and free (bytes < 0; a failed allocation is
 * reported again negated, post = true), from any thread. Counting only,
 * never refusing. */
static bool embree_memory(void *user, ssize_t bytes, bool post)
{
    (void)post;
    sunlit_device *device = user;
    atomic_fetch_add_explicit(&device->embree_bytes, (long long)bytes, memory_order_relaxed);
    return true;
}

int64_t sunlit__device_embree_bytes(const sunlit_device *device)
{
    return device ? (int64_t)atomic_load(&((sunlit_device *)device)->embree_bytes) : 0;
}

static pthread_once_t default_once = PTHREAD_ONCE_INIT;
static sunlit_device *default_device;
static sunlit_status default_status = SUNLIT_OK;
static char default_message[SUNLIT__DEVICE_MESSAGE_SIZE];

static void make_default_device(void)
{
    default_status = sunlit_device_create(NULL, &default_device);
    if (default_status != SUNLIT_OK) {
        default_device = NULL;
        snprintf(default_message, sizeof default_message, "%s", sunlit_last_error());
    }
}

sunlit_device *sunlit__device_default(void)
{
    pthread_once(&default_once, make_default_device);
    if (!default_device)
        sunlit__fail(default_status, "the default device: %s", default_message);
    return default_device;
}

sunlit_status sunlit__device_embree(sunlit_device *device, RTCDevice *out)
{
    if (!device || !out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "the Embree device: NULL argument");
    sunlit_status status = SUNLIT_OK;
    pthread_mutex_lock(&device->lock);
    if (!device->rtc) {
        /* Embree's tasking system gets the device's thread count; "verbose=0"
         * keeps it from printing (rtcNewDevice's configuration string,
         * Embree 3 API reference). */
        char config[64];
        snprintf(config, sizeof config, "threads=%d,verbose=0", device->thread_count);
        RTCDevice rtc = rtcNewDevice(config);
        if (!rtc) {
            enum RTCError code = rtcGetDeviceError(NULL);
            status = sunlit__fail(embree_status(code) == SUNLIT_OK ? SUNLIT_ERROR_INTERNAL
                                                                   : embree_status(code),
                                  "Embree: rtcNewDevice(\"%s\") failed: %s", config,
                                  embree_error_name(code));
            device->last_status = status;
            snprintf(device->last_error, sizeof device->last_error, "%s", sunlit_last_error());
        } else {
            rtcSetDeviceErrorFunction(rtc, embree_error, device);
            rtcSetDeviceMemoryMonitorFunction(rtc, embree_memory, device);
            device->rtc = rtc;
            atomic_store(&device->has_rtc, 1);
        }
    }
    pthread_mutex_unlock(&device->lock);
    if (status == SUNLIT_OK)
        *out = device->rtc;
    return status;
}

sunlit_status sunlit_device_init_embree(sunlit_device *device)
{
    if (!device)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_device_init_embree: device is NULL");
    RTCDevice rtc;
    return sunlit__device_embree(device, &rtc);
}

int sunlit_device_has_embree(const sunlit_device *device)
{
    return device ? atomic_load(&((sunlit_device *)device)->has_rtc) : 0;
}
