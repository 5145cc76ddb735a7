/*
 * sunlit_core.h — what every module of the Sunlit API shares: visibility,
 * the version, status codes and the last error, the struct layouts and enum
 * values bindings check their mirrors against, and devices (the worker
 * threads and the Embree device). Included by every other module header;
 * programs include "sunlit.h".
 *
 * Conventions (see docs/api.md for the long form):
 *   - Every fallible call returns sunlit_status; SUNLIT_OK is 0 and values are
 *     never renumbered. Results come back through out-pointers, which are left
 *     untouched on failure.
 *   - When a call fails, sunlit_last_error() returns a message with the detail
 *     (the file, the offset or line, what was expected). The message belongs to
 *     the calling thread, like errno: each thread sees its own last failure.
 *     Calls that take a device also record their failure on the device
 *     (sunlit_device_last_error), where worker threads' failures land too.
 *   - Handles are opaque; each create/load has a destroy, and destroy(NULL) is
 *     a no-op.
 *   - Reference-counted handles, the complete list: sunlit_image,
 *     sunlit_brdf, sunlit_material, sunlit_environment, sunlit_texture and
 *     sunlit_shader. Each has _retain and _release; it starts with one
 *     reference, its creator's, and _destroy is _release of that reference.
 *     The counts are C11 atomics (retain and release are thread-safe on any
 *     handle). Whatever keeps one of them beyond a call retains it, so the
 *     caller may destroy its own handle at once: a scene retains its
 *     materials and its environment, a material its BRDF table and its
 *     shading program, a program its textures. A shared handle is
 *     read-only by contract. sunlit_device, sunlit_extraction, sunlit_scene
 *     and sunlit_render are not counted: their creator destroys each once,
 *     after everything made from it that the comments name (a device after
 *     its scenes and renders, a scene after its renders).
 *   - Parameter and result structs are plain data whose first field is
 *     `size_t size`, set by sunlit_<x>_params_init() / sunlit_<x>_init()
 *     (which also fill the defaults) and checked by the library (Embree's
 *     byteSize idiom): fields are only appended, so a caller compiled
 *     against an older, shorter struct keeps working. A size below the
 *     struct's minimum (its size in release 0.2) or above the library's is
 *     refused with a message naming the struct. No public struct nests
 *     another. Arrays of result structs: set every element's size; the
 *     first one's is the stride. sunlit_struct_layout() exports every
 *     struct's size and field offsets and types, and sunlit_enum_layout()
 *     every enum's values, for bindings.
 *   - Every choice among named values is an enum type, whose values are
 *     pinned: new values are appended, none is renumbered.
 *   - The library never prints, exits or aborts.
 *   - Thread safety: functions taking a const handle may run concurrently on
 *     the same handle; functions taking a non-const handle must not overlap
 *     with any other call on that handle.
 *
 * Geometry and units:
 *   - World is Z-up, right-handed (Blender). North is +Y, east is +X for an
 *     unrotated panorama; azimuth is measured from north towards east.
 *   - Equirectangular mapping is Blender's: the image centre looks along +X,
 *     u grows towards -Y, row 0 (the top row) is the zenith.
 *   - Pixels are linear Rec.709 RGB. Luminance Y = 0.2126 R + 0.7152 G +
 *     0.0722 B (ITU-R BT.709). Luminance in cd/m^2 = Y * nits_per_unit.
 *   - Illuminance in lux; solid angle in steradians; angles in the API are
 *     degrees unless a name ends in _rad.
 */
#ifndef SUNLIT_CORE_H
#define SUNLIT_CORE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- visibility ---------------------------------------------------------- */

#if defined(SUNLIT_BUILDING_LIBRARY) && defined(__GNUC__)
#define SUNLIT_API __attribute__((visibility("default")))
#else
#define SUNLIT_API
#endif

/* ---- version ------------------------------------------------------------- */

#define SUNLIT_VERSION_MAJOR 0
#define SUNLIT_VERSION_MINOR 2
#define SUNLIT_VERSION_PATCH 0
#define SUNLIT_VERSION_NUMBER \
    (SUNLIT_VERSION_MAJOR * 10000 + SUNLIT_VERSION_MINOR * 100 + SUNLIT_VERSION_PATCH)

/* The version the library was built as: compare with SUNLIT_VERSION_NUMBER to
 * detect a header/library mismatch. Thread-safe. */
SUNLIT_API unsigned sunlit_version_number(void);
/* "MAJOR.MINOR.PATCH"; static storage, never freed. Thread-safe. */
SUNLIT_API const char *sunlit_version_string(void);

/* ---- status and errors --------------------------------------------------- */

/* Values are pinned: new codes are appended, none is ever renumbered. */
typedef enum sunlit_status {
    SUNLIT_OK = 0,
    SUNLIT_ERROR_INVALID_ARGUMENT = 1, /* NULL pointer, out-of-range value */
    SUNLIT_ERROR_OUT_OF_MEMORY = 2,
    SUNLIT_ERROR_IO = 3,          /* a file could not be opened, read or written */
    SUNLIT_ERROR_FORMAT = 4,      /* a file's content is malformed or truncated */
    SUNLIT_ERROR_UNSUPPORTED = 5, /* valid input this version does not handle */
    SUNLIT_ERROR_NO_SOLUTION = 6, /* a fit or a model has no answer for the input */
    SUNLIT_ERROR_CANCELLED = 7,
    SUNLIT_ERROR_INTERNAL = 8,    /* a bug: please report the message */
    /* The handle is in use by work that has not ended (sunlit_scene_commit
     * while a render of the scene runs): the call may succeed once that
     * work is cancelled or has finished; nothing was changed. */
    SUNLIT_ERROR_BUSY = 9
} sunlit_status;

/* The enum's name as a string ("SUNLIT_ERROR_IO"); static storage. Unknown
 * values give "SUNLIT_ERROR_UNKNOWN". Thread-safe. */
SUNLIT_API const char *sunlit_status_name(sunlit_status status);

/* The message of the last call that failed on this thread, or "" if none has.
 * The pointer stays valid until the next failing call on this thread. */
SUNLIT_API const char *sunlit_last_error(void);

/* Forget this thread's last error message. */
SUNLIT_API void sunlit_clear_error(void);

/* ---- struct layouts ------------------------------------------------------- */

/* The layout of the public struct named `type` ("sunlit_detect_params") as
 * this library was compiled: *size receives its sizeof, *min_size the
 * smallest size field it accepts (its size in release 0.2, where every
 * struct got its size field; fields appended later leave it), *field_count
 * the number of its fields. Any output may be NULL. For bindings (ctypes,
 * cffi) to check their mirrors when they load the library.
 * SUNLIT_ERROR_INVALID_ARGUMENT naming `type` when it is not a public
 * struct. Static data; thread-safe. */
SUNLIT_API sunlit_status sunlit_struct_layout(const char *type, size_t *size, size_t *min_size,
                                              int *field_count);

/* Field `index` (0 .. field_count-1, in declaration order; `size` first)
 * of struct `type`: its name (static storage), offsetof and sizeof (an
 * array field's whole size). Any output may be NULL. Thread-safe. */
SUNLIT_API sunlit_status sunlit_struct_field(const char *type, int index, const char **name,
                                             size_t *offset, size_t *size);

/* The number of public structs, and the name of struct `index`
 * (0 .. count-1; NULL outside), static storage: the list the layout
 * functions know. Thread-safe. */
SUNLIT_API int sunlit_struct_count(void);
SUNLIT_API const char *sunlit_struct_name(int index);

/* What a field of a public struct holds, as the compiler sees its type:
 * with sunlit_struct_field_type a binding checks that each mirror field
 * has the field's type, not only its offset and size (a signed/unsigned or
 * an int/float swap keeps both). Values are pinned. */
typedef enum sunlit_field_kind {
    SUNLIT_FIELD_SIGNED = 0,   /* a signed integer: int, int32_t, int64_t */
    SUNLIT_FIELD_UNSIGNED = 1, /* an unsigned integer: unsigned, uint32_t, size_t */
    SUNLIT_FIELD_FLOAT = 2,    /* float or double */
    SUNLIT_FIELD_CHAR = 3,     /* char (the characters of a text array) */
    SUNLIT_FIELD_POINTER = 4,  /* any pointer: a handle, a caller's array, a string */
    SUNLIT_FIELD_ENUM = 5      /* a value of the public enum *enum_name names */
} sunlit_field_kind;

/* The type of field `index` of struct `type` (as for sunlit_struct_field):
 * *kind, *element_size (sizeof one element: the field's whole size, or an
 * array element's), *element_count (1, or the array's length) and
 * *enum_name (the enum's name, static storage, for SUNLIT_FIELD_ENUM; else
 * NULL). Any output may be NULL. SUNLIT_ERROR_INVALID_ARGUMENT naming the
 * struct or the index when either is unknown. Static data; thread-safe. */
SUNLIT_API sunlit_status sunlit_struct_field_type(const char *type, int index,
                                                  sunlit_field_kind *kind,
                                                  size_t *element_size, size_t *element_count,
                                                  const char **enum_name);

/* The public enums as this library was compiled, for bindings to check the
 * values they hold (which are pinned, but a copy can be wrong): the number
 * of enums, the name of enum `index` (0 .. count-1; NULL outside, static
 * storage), the sizeof and the number of constants of enum `type`
 * ("sunlit_sampler"), and the name (static storage) and value of its
 * constant `index`, in declaration order. Any output may be NULL. SUNLIT_ERROR_INVALID_ARGUMENT
 * naming `type` or the index when either is unknown. Thread-safe. */
SUNLIT_API int sunlit_enum_count(void);
SUNLIT_API const char *sunlit_enum_name(int index);
SUNLIT_API sunlit_status sunlit_enum_layout(const char *type, size_t *size, int *constant_count);
SUNLIT_API sunlit_status sunlit_enum_constant(const char *type, int index, const char **name,
                                              int64_t *value);

/* ---- devices and threads (module device) ---------------------------------- */

/* A device: the threads and the Embree device that scenes and renders
 * belong to (after Embree's RTCDevice). It owns one fixed pool of worker
 * threads that every parallel call taking the device runs on, and the
 * Embree device, created lazily the first time a scene needs it (or by
 * sunlit_device_init_embree), so that callers who only analyse maps never
 * pay for it. Calls that take no device run on the library's default pool
 * (one thread per online processor, made on first use and kept for the
 * life of the process).
 *
 * Errors are kept twice: as this thread's last error (sunlit_last_error)
 * and on the device (sunlit_device_last_error), because work done for a
 * device can fail on one of its worker threads, or in an Embree callback,
 * rather than on the thread that asked for it.
 *
 * Thread safety: a device may be used by any number of threads at once
 * (its pool runs one parallel loop at a time and queues the others);
 * sunlit_device_destroy must not overlap any other use of it and comes
 * after every scene and render made on it is destroyed. */
typedef struct sunlit_device sunlit_device;

typedef struct sunlit_device_params {
    size_t size;      /* sizeof(sunlit_device_params), set by _init */
    /* Threads in all, the caller's included (a parallel loop runs on the
     * calling thread as well): 0 = one per online processor, else 1..256. */
    int thread_count;
} sunlit_device_params;

/* Defaults: thread_count 0. */
SUNLIT_API void sunlit_device_params_init(sunlit_device_params *params);

/* A new device (params NULL = defaults); *out receives it, the caller
 * destroys it. Starts thread_count - 1 worker threads, which sleep until
 * work comes; fails with SUNLIT_ERROR_OUT_OF_MEMORY, starting nothing, if
 * the system refuses one. Thread-safe. */
SUNLIT_API sunlit_status sunlit_device_create(const sunlit_device_params *params,
                                              sunlit_device **out);

/* Join the device's threads, release its Embree device and free it; NULL is
 * a no-op. */
SUNLIT_API void sunlit_device_destroy(sunlit_device *device);

/* The device's thread count (the caller's thread included); 0 for NULL. */
SUNLIT_API int sunlit_device_thread_count(const sunlit_device *device);

/* Create the device's Embree device now rather than on first use (to pay
 * its cost up front, or to learn early that this CPU cannot run it). The
 * Embree device is configured with the device's thread count
 * ("threads=N"), and its errors are recorded as the device's last error
 * (Embree's error callback, rtcSetDeviceErrorFunction) as well as that
 * thread's. Idempotent; thread-safe. */
SUNLIT_API sunlit_status sunlit_device_init_embree(sunlit_device *device);

/* 1 once the device's Embree device exists, else 0 (0 for NULL). */
SUNLIT_API int sunlit_device_has_embree(const sunlit_device *device);

/* The message and status of the last failure recorded on the device, by
 * whichever thread it happened on ("" and SUNLIT_OK when none). The
 * pointer stays valid until the device records another failure or is
 * destroyed; read it while no call on the device is running. "" for NULL.
 * status may be NULL. */
SUNLIT_API const char *sunlit_device_last_error(const sunlit_device *device,
                                                sunlit_status *status);

/* Forget the device's last error. */
SUNLIT_API void sunlit_device_clear_error(sunlit_device *device);

#ifdef __cplusplus
}
#endif

#endif /* SUNLIT_CORE_H */
