/*
 * sunlit.h — the public C API of Sunlit, and its reference.
 *
 * Sunlit finds the sun and other bright sources in an equirectangular HDR
 * panorama, takes them out of the map as parallel (directional) sources with
 * the energy they held, checks the map against physical daylight models and
 * corrects a sun the photograph underestimated. The method is that of
 * Valiev, Voloboy, Galaktionov, "Improved model of IBL sunlight simulation"
 * (called "the paper" below).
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
 *   - Images and BRDF tables are reference counted (_retain / _release;
 *     _destroy releases the creator's reference): what a scene shares, it
 *     retains.
 *   - Handles are opaque; each create/load has a destroy, and destroy(NULL) is
 *     a no-op.
 *   - Parameter and result structs are plain data whose first field is
 *     `size_t size`, set by sunlit_<x>_params_init() / sunlit_<x>_init()
 *     (which also fill the defaults) and checked by the library (Embree's
 *     byteSize idiom): fields are only appended, so a caller compiled
 *     against an older, shorter struct keeps working. A size below the
 *     struct's minimum (its size in release 0.2) or above the library's is
 *     refused with a message naming the struct. No public struct nests
 *     another. Arrays of result structs: set every element's size; the
 *     first one's is the stride. sunlit_struct_layout() exports every
 *     struct's size and field offsets for bindings.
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
#ifndef SUNLIT_H
#define SUNLIT_H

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
    SUNLIT_ERROR_INTERNAL = 8     /* a bug: please report the message */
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

/* ---- images (module image) ----------------------------------------------- */

typedef struct sunlit_image sunlit_image;

/* Where an image's nits_per_unit (cd/m^2 per pixel unit of luminance) came
 * from. Reports say which, since every absolute figure depends on it. */
typedef enum sunlit_nits_source {
    SUNLIT_NITS_DEFAULT = 0,  /* nothing said: 1 nit per unit was assumed */
    SUNLIT_NITS_FILE = 1,     /* OpenEXR whiteLuminance or Radiance EXPOSURE */
    SUNLIT_NITS_CALLER = 2    /* set by sunlit_image_set_nits_per_unit() */
} sunlit_nits_source;

/* The largest map sunlit_image_load reads, in pixels, for the file's display
 * window and for its data window alike: 2^29 (32768 x 16384, 6 GiB as RGB
 * floats), twice the largest panoramas published. A header claiming more is
 * refused with SUNLIT_ERROR_UNSUPPORTED before anything is allocated, since
 * a file of a few hundred bytes can claim any size. */
#define SUNLIT_IMAGE_MAX_PIXELS ((int64_t)1 << 29)

/* Read any format OpenImageIO reads (.exr, .hdr, .tif, .pfm, .png, .jpg, ...)
 * as linear float RGB: grey images are replicated, alpha and extra channels
 * dropped.
 *   - The image is the file's DISPLAY window (OpenEXR displayWindow; other
 *     formats have one window): pixels of the data window outside it are
 *     dropped, display pixels the data window does not cover are black, and
 *     sunlit_image_get_file_info() reports both.
 *   - Integer files OpenImageIO marks sRGB-encoded (oiio:ColorSpace "sRGB":
 *     PNG and JPEG by default), and 8-bit files that name no linear colour
 *     space, are decoded to linear with the IEC 61966-2-1 sRGB EOTF (a
 *     "GammaCorrectedX" colour space with v^X) and flagged as low dynamic
 *     range. Float files are scene-linear and never decoded.
 *   - nits_per_unit is taken from the file's metadata when present: OpenEXR
 *     whiteLuminance; for a Radiance .hdr the format's own unit, radiance in
 *     W/(sr m^2) times EXPOSURE (1 when the header has no EXPOSURE line, the
 *     Radiance file format's default), so nits_per_unit = 179 / EXPOSURE with
 *     Radiance's 179 lm/W efficacy; a .hdr with EXPOSURE=1 and one without
 *     are the same picture and get the same scale (SUNLIT_NITS_FILE).
 * Memory: the pixels are read straight into the image, a strip of rows at a
 * time (about 24 MiB), or, when the windows differ, through a strip buffer
 * of about 16 MiB; never through a full-size copy.
 * Speed: each strip is measured as it arrives, on a second thread while
 * the next one is decoded (the pixel counts, extreme luminances and row
 * sums that sunlit_detect and sunlit_analyze need, 200 bytes per row of
 * the upper hemisphere), so those calls do not pass over the map again
 * (docs/detection.md, "What detection and analysis read").
 * *out receives a new image the caller destroys. Pixel values are kept as
 * read, NaN, Inf and negative values included: the analyses count them and
 * keep them out of every sum.
 * Failures name the file: SUNLIT_ERROR_IO when it cannot be opened or is
 * not a regular file (a folder, a device, a FIFO), SUNLIT_ERROR_FORMAT when
 * it is empty, not an image, or truncated or damaged in its pixel data,
 * SUNLIT_ERROR_UNSUPPORTED beyond SUNLIT_IMAGE_MAX_PIXELS or for a volume.
 * Thread-safe (distinct paths or not). */
SUNLIT_API sunlit_status sunlit_image_load(const char *path, sunlit_image **out);

/* How a loaded file was turned into the image (plain data; start with
 * sunlit_image_file_info_init). All windows are in the file's pixel
 * coordinates (OpenEXR's, y down); an image not loaded from a file reports
 * both windows as 0, 0, width, height and no flags. */
typedef struct sunlit_image_file_info {
    size_t size; /* sizeof(sunlit_image_file_info), set by _init */
    int display_x, display_y, display_width, display_height; /* = the image */
    int data_x, data_y, data_width, data_height;             /* what the file holds */
    /* 1 when the data window is not the display window: the analysis warns
     * with SUNLIT_WARN_PARTIAL_DATA_WINDOW. */
    int partial_data_window;
    int64_t uncovered_pixels; /* display pixels with no data: set to black */
    int64_t dropped_pixels;   /* data pixels outside the display window */
    /* 1 for an 8-bit file or one whose values are display-encoded (sRGB or
     * gamma): decoded to linear, but its range is that of a display picture,
     * not of the scene (SUNLIT_WARN_LOW_DYNAMIC_RANGE_FILE). */
    int low_dynamic_range;
    int decoded_to_linear; /* 1: the sRGB EOTF (or the gamma) was applied */
    int bits_per_channel;  /* of the file's pixel type: 8, 16, 32, ...; 32 if not a file */
} sunlit_image_file_info;

SUNLIT_API void sunlit_image_file_info_init(sunlit_image_file_info *info);
/* Fill *info (its size field must be set by _init). Thread-safe. */
SUNLIT_API sunlit_status sunlit_image_get_file_info(const sunlit_image *image,
                                                    sunlit_image_file_info *info);

/* A new width x height image. rgb, if not NULL, holds width*height*3 floats
 * in row-major order, top row first, and is copied (and measured as it is,
 * as sunlit_image_load measures); otherwise the image is black.
 * nits_per_unit starts at 1 (SUNLIT_NITS_DEFAULT). */
SUNLIT_API sunlit_status sunlit_image_create(int width, int height, const float *rgb,
                                             sunlit_image **out);

/* A deep copy of src (pixels and nits_per_unit). */
SUNLIT_API sunlit_status sunlit_image_clone(const sunlit_image *src, sunlit_image **out);

/* Release the caller's reference (sunlit_image_release): the image is
 * freed when no one else holds it; NULL is a no-op. */
SUNLIT_API void sunlit_image_destroy(sunlit_image *image);

/* Reference counting, for what scenes and environments share. An image
 * starts with one reference, its creator's. sunlit_image_retain adds one;
 * sunlit_image_release (and sunlit_image_destroy, the same call) drops one
 * and frees the image when the count reaches 0. A scene that keeps an image
 * retains it, so its caller may destroy its own handle at once: the pixels
 * live on until the scene lets go. The counts are C11 atomics, so retain
 * and release are thread-safe on any image; but a shared image is
 * read-only by contract: do not change its pixels (pixels_mutable,
 * set_nits_per_unit, extraction_apply) while anyone else holds it. NULL is
 * a no-op for both. */
SUNLIT_API void sunlit_image_retain(sunlit_image *image);
SUNLIT_API void sunlit_image_release(sunlit_image *image);

/* The number of references held (0 for NULL): for tests and diagnostics,
 * stale as soon as another thread retains or releases. */
SUNLIT_API int sunlit_image_reference_count(const sunlit_image *image);

/* A new width x height image from a caller's buffer of floats, copied once
 * into the image (linear RGB; values kept as given, NaN and negative
 * included):
 *   channels          1 (grey: replicated to R, G, B), 3 (RGB) or 4 (RGBA:
 *                     alpha dropped); each pixel's channels adjacent;
 *   row_stride_bytes  from one row's first float to the next row's, a
 *                     multiple of sizeof(float) and at least a packed row;
 *                     0 = packed (width * channels * 4);
 *   flip_vertical     0: the buffer's first row is the top row (the
 *                     library's order); 1: it is the BOTTOM row, as
 *                     Blender's image pixels (RGBA floats, bottom row first)
 *                     and OpenGL textures are.
 * data must hold (height - 1) * stride + width * channels floats' bytes
 * (the last row needs no padding). nits_per_unit starts at 1
 * (SUNLIT_NITS_DEFAULT). *out receives a new image the caller destroys.
 * Thread-safe. */
SUNLIT_API sunlit_status sunlit_image_create_from_buffer(int width, int height, int channels,
                                                         size_t row_stride_bytes,
                                                         int flip_vertical, const float *data,
                                                         sunlit_image **out);

/* Copy the image's pixels into a caller's buffer with 3 (RGB) or 4 channels
 * (RGBA, alpha 1), a row stride in bytes (0 = packed; else a multiple of
 * sizeof(float), at least a packed row) and flip_vertical as above (1:
 * the bottom row is written first). Size query first: with out NULL,
 * *needed_bytes receives the bytes needed,
 * (height - 1) * stride + width * channels * 4, and nothing is written.
 * A capacity_bytes below that fails with SUNLIT_ERROR_INVALID_ARGUMENT,
 * writing nothing, the size needed in the message and in *needed_bytes.
 * Bytes between rows (the stride's padding) are left as they were.
 * needed_bytes may be NULL. Thread-safe on a const image. */
SUNLIT_API sunlit_status sunlit_image_copy_to_buffer(const sunlit_image *image, int channels,
                                                     size_t row_stride_bytes, int flip_vertical,
                                                     float *out, size_t capacity_bytes,
                                                     size_t *needed_bytes);

SUNLIT_API int sunlit_image_width(const sunlit_image *image);
SUNLIT_API int sunlit_image_height(const sunlit_image *image);

/* Borrowed pointer to width*height*3 floats, top row first; valid until the
 * image is destroyed. The mutable form is for callers that build images.
 * The library cannot see writes through it, so from the first call of
 * sunlit_image_pixels_mutable on, the image is no longer measured once:
 * sunlit_detect, sunlit_analyze and sunlit_image_horizontal_illuminance
 * each read its pixels afresh (one pass over the map each, correct
 * whenever the pixels were written). Build the pixels in your own buffer
 * and pass them to sunlit_image_create to keep the fast path. */
SUNLIT_API const float *sunlit_image_pixels(const sunlit_image *image);
SUNLIT_API float *sunlit_image_pixels_mutable(sunlit_image *image);

/* cd/m^2 per unit of pixel luminance and where that figure came from
 * (source may be NULL). */
SUNLIT_API double sunlit_image_nits_per_unit(const sunlit_image *image,
                                             sunlit_nits_source *source);
/* Set by the caller; nits_per_unit must be finite and > 0. */
SUNLIT_API sunlit_status sunlit_image_set_nits_per_unit(sunlit_image *image,
                                                        double nits_per_unit);

/* Write the image as a float OpenEXR (ZIP compression) with whiteLuminance
 * set to nits_per_unit. The file is written beside its destination and
 * renamed over it only when complete, so a failure never leaves a partial
 * file and never damages an existing one. */
SUNLIT_API sunlit_status sunlit_image_write_exr(const sunlit_image *image, const char *path);

/* Write 8-bit sRGB pixels (width*height*3 bytes, top row first) in the format
 * the extension names (.png, .jpg, .tif). Same atomic replacement. */
SUNLIT_API sunlit_status sunlit_image_write_ldr(const char *path, int width, int height,
                                                const uint8_t *srgb);

/* Draw one line of UTF-8 `text` into 8-bit sRGB pixels (width*height*3
 * bytes, top row first: what sunlit_image_write_ldr takes), for labels on
 * pictures. The left end of its baseline is at pixel (x, y); glyphs are
 * text_height_px high nominally (4..512), in colour rgb, with a dark halo
 * of max(1, text_height_px / 12) pixels so they read on any background;
 * what falls outside the picture is clipped. srgb NULL only measures.
 * *text_width_px (may be NULL) receives the text's width in pixels.
 * The font (FreeType, through OpenImageIO's text renderer): the file named
 * by $SUNLIT_FONT when set, else DejaVu Sans from the usual system font
 * folders (Debian's fonts-dejavu-core), else the font OpenImageIO finds
 * itself; SUNLIT_ERROR_UNSUPPORTED naming the places looked in when there
 * is none. Thread-safe on distinct buffers. */
SUNLIT_API sunlit_status sunlit_ldr_draw_text(uint8_t *srgb, int width, int height, int x, int y,
                                              int text_height_px, const uint8_t rgb[3],
                                              const char *text, int *text_width_px);

/* ---- equirectangular geometry (module image) ----------------------------- */

/* Blender's mapping (Cycles direction_to_equirectangular), with u, v in
 * [0, 1] over the image: u = 0 is the left edge, v = 0 the TOP edge.
 *   direction: x = cos(e) cos(p), y = cos(e) sin(p), z = sin(e),
 *   with p = 2 pi (0.5 - u) and elevation e = pi (0.5 - v).
 * dir is unit length. Thread-safe, pure. */
SUNLIT_API void sunlit_equirect_direction(double u, double v, double dir[3]);

/* The inverse: u in [0, 1), v in [0, 1]. dir need not be unit length but must
 * not be zero (a zero vector gives u = v = 0.5). Thread-safe, pure. */
SUNLIT_API void sunlit_equirect_uv(const double dir[3], double *u, double *v);

/* Solid angle in sr of any pixel of row `row` of a width x height map,
 * integrated exactly over the row's band of elevation:
 * (2 pi / W) * (sin e_top - sin e_bottom). The map sums to 4 pi exactly; the
 * midpoint form (2 pi / W)(pi / H) sin(theta_row) differs by O(1/H^2). */
SUNLIT_API double sunlit_equirect_pixel_solid_angle(int width, int height, int row);

/* Elevation (degrees above the horizon) and azimuth (degrees from north, +Y,
 * towards east, +X, in [0, 360)) of a direction. Thread-safe, pure. */
SUNLIT_API void sunlit_direction_to_elevation_azimuth(const double dir[3],
                                                      double *elevation_deg,
                                                      double *azimuth_deg);
SUNLIT_API void sunlit_elevation_azimuth_to_direction(double elevation_deg,
                                                      double azimuth_deg, double dir[3]);

/* Rec.709 luminance of a linear RGB triple (ITU-R BT.709 coefficients). */
SUNLIT_API double sunlit_luminance(const float rgb[3]);

/* ---- detection of bright sources (module detect; paper section 2) -------- */

/* How the pixels of a detected region are replaced in the residual map. In
 * both modes residual + sources holds exactly the energy of the original. */
typedef enum sunlit_fill_mode {
    /* The paper's choice: region pixels become 0 and the source takes all
     * their energy, sky background included. */
    SUNLIT_FILL_ZERO = 0,
    /* Region pixels are filled from the sky around the region (row and
     * column interpolation between the nearest pixels outside it), and only
     * the excess over that fill goes into the source. Keeps the background
     * continuous and the source free of sky (the default). */
    SUNLIT_FILL_SURROUND = 1
} sunlit_fill_mode;

typedef struct sunlit_detect_params {
    size_t size; /* sizeof(sunlit_detect_params), set by its _init */
    /* T1 = t1_factor * mean luminance of the 45x45 degree segment holding the
     * pixel: the threshold above which a pixel may seed a source. */
    double t1_factor;
    /* T3 = t3_factor * mean luminance of the seed's segment: the minimal
     * luminance of a pixel that belongs to the source. */
    double t3_factor;
    /* R, the largest angular radius of one region, degrees. */
    double radius_deg;
    /* A seed must also exceed hemisphere_factor * the mean luminance of the
     * whole upper hemisphere (0 = off). The segment thresholds alone take a
     * patch of bright sky in a dark segment (a courtyard under a roof) for a
     * source; a sun or a lamp stands far above the whole sky as well. */
    double hemisphere_factor;
    /* A seed must also exceed this absolute luminance (map units, 0 = off). */
    double min_seed_luminance;
    /* At most this many sources, brightest first. */
    int max_sources;
    sunlit_fill_mode fill;
    /* Relative tolerance of "at the map's ceiling" (its largest channel
     * value) in the clipping test; generous because lossy codecs (OpenEXR
     * DWAA/DWAB) scatter a clamped plateau by several per cent. */
    double clip_tolerance;
} sunlit_detect_params;

/* Defaults: t1_factor 30, t3_factor 3, radius_deg 6, hemisphere_factor 100,
 * min_seed_luminance 0, max_sources 16, fill SUNLIT_FILL_SURROUND,
 * clip_tolerance 0.1. The reasons for each are in docs/detection.md. */
SUNLIT_API void sunlit_detect_params_init(sunlit_detect_params *params);

/* Check params (size field and every range) as sunlit_detect would, without
 * a map: SUNLIT_ERROR_INVALID_ARGUMENT with a message naming the field
 * ("t1_factor -3: must be > 0"), so that a caller can refuse bad settings
 * before it reads any file. Thread-safe, pure. */
SUNLIT_API sunlit_status sunlit_detect_params_validate(const sunlit_detect_params *params);

/* One detected source, as a parallel light. Illuminances use the map's
 * nits_per_unit at detection time. */
typedef struct sunlit_source {
    size_t size; /* sizeof(sunlit_source), set by its _init */
    double direction[3];        /* unit, luminance-weighted mean over the region */
    double elevation_deg;       /* above the horizon */
    double azimuth_deg;         /* from north (+Y) towards east (+X), [0, 360) */
    double angular_radius_deg;  /* of the disc with the region's solid angle */
    double solid_angle_sr;      /* of the region's pixels */
    int64_t pixels;             /* pixels in the region */
    /* Irradiance at normal incidence, per channel, in map units * sr (W/m^2
     * when the map is in W/(m^2 sr)): the energy the parallel light carries. */
    double irradiance_rgb[3];
    double illuminance_normal_lx; /* luminance of irradiance_rgb * nits_per_unit */
    double illuminance_h_lx;      /* on a horizontal plane: sum of L cos(theta) dw */
    double peak_luminance;        /* brightest pixel of the region, map units */
    /* 1: the source looks clipped: at least two of its pixels sit at the
     * map's ceiling, they hold at least 40% of its energy, and its peak is
     * less than 1e4 times the sky around it (a real sun is 4e4-1e5 times
     * its sky). Its energy is then a lower bound. Never set on the sun of
     * a map with a known scale that carries at least half the IES clear-sky
     * direct normal illuminance for its elevation: a clamp loses far more. */
    int clipped;
    /* Fields appended after the first release. */
    /* Angular radius of what casts the shadow, degrees: the sun's true
     * 0.2666 deg when the source is the sun (is_sun), otherwise the radius of
     * the source's measured core, the disc with the solid angle of the
     * region's pixels whose luminance excess over the fill is at least half
     * the region's peak excess (its full width at half maximum). A lamp
     * standing in for the source takes this radius and the whole region's
     * energy (irradiance_rgb). */
    double disc_radius_deg;
    /* Angular radius of the disc with the solid angle of the region the
     * energy was gathered from (angular_radius_deg is its deprecated alias,
     * kept for one release). */
    double region_radius_deg;
    /* 1: this source is taken as the sun: the brightest source above the
     * horizon whose colour is plausible daylight. */
    int is_sun;
    /* 0: the source's colour is implausible for daylight or a lamp (a
     * corrupted file); corrections and lamps then use its luminance with a
     * daylight white (daylight_rgb) instead of irradiance_rgb's colour.
     * Plausible: irradiance_rgb's chromaticity within 0.05 of the Planckian
     * locus from 1000 to 20000 K in CIE 1960 (u, v) (|colour_duv| <= 0.05;
     * the locus by Krystek 1985; docs/detection.md). */
    int colour_plausible;
    /* The colour a lamp should take, normalised to luminance 1 (Rec.709
     * weights): the source's own chromaticity when colour_plausible, else
     * the Rec.709 white (1, 1, 1), which is CIE D65 daylight. */
    double daylight_rgb[3];
    /* Signed distance of irradiance_rgb's chromaticity from the Planckian
     * locus (1000-20000 K) in CIE 1960 (u, v), positive towards green (the
     * Duv of CIE 15:2004 / ANSI C78.377); 1 when the source has no
     * chromaticity (zero or negative luminance). */
    double colour_duv;
} sunlit_source;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_source_init(sunlit_source *value);

typedef struct sunlit_extraction sunlit_extraction;

/* Find the bright sources of the upper hemisphere of an equirectangular map
 * and decide the residual map (see sunlit_fill_mode). params may be NULL for
 * the defaults. *out receives a new extraction the caller destroys; it does
 * not refer to `map` afterwards. The extraction keeps the residual as the
 * changed pixels only: memory is about half a byte per map pixel during the
 * call and 20 bytes per region pixel after it. Maps that are not 2:1 are
 * accepted (and flagged by sunlit_analyze); maps narrower than 4 or shorter
 * than 2 pixels, and maps with no valid pixel (all NaN, Inf or of negative
 * luminance), are refused with SUNLIT_ERROR_INVALID_ARGUMENT. Pixels of
 * negative luminance within R of a seed (a lossy codec's ringing) join its
 * region: the residual gets the fill there and the source their signed
 * energy. */
SUNLIT_API sunlit_status sunlit_detect(const sunlit_image *map,
                                       const sunlit_detect_params *params,
                                       sunlit_extraction **out);

SUNLIT_API void sunlit_extraction_destroy(sunlit_extraction *extraction);

SUNLIT_API int sunlit_extraction_source_count(const sunlit_extraction *extraction);

/* Copy source `index` (0 = brightest by illuminance_normal_lx) to *out. */
SUNLIT_API sunlit_status sunlit_extraction_source(const sunlit_extraction *extraction,
                                                  int index, sunlit_source *out);

/* The residual map: a new image (the caller destroys it) equal to `map`,
 * the map that was detected, with every region's pixels replaced. */
SUNLIT_API sunlit_status sunlit_extraction_residual(const sunlit_extraction *extraction,
                                                    const sunlit_image *map, sunlit_image **out);

/* The same in place: turns `map` (the map that was detected) into the
 * residual, with no memory beyond it. The map's measured statistics are
 * dropped with its old pixels: later calls read the residual afresh. */
SUNLIT_API sunlit_status sunlit_extraction_apply(const sunlit_extraction *extraction,
                                                 sunlit_image *map);

/* Pixel indices (row * width + column) of source `index`'s region. Size
 * query first: with indices NULL, *count receives the number; otherwise up to
 * capacity indices are written and *count receives the number written. */
SUNLIT_API sunlit_status sunlit_extraction_region(const sunlit_extraction *extraction,
                                                  int index, int64_t *indices,
                                                  int64_t capacity, int64_t *count);

/* Rebuild the extraction a detection made, from what it saved, without
 * detecting again (a render farm detects once per job and its tasks
 * rebuild): `map`, the map that was detected, with the nits_per_unit it
 * had then; `params`, the detection's parameters (NULL = the defaults; the
 * fill mode decides the residual, radius_deg the overlay); its sources
 * (sunlit_extraction_source, brightest first) and each one's region
 * (sunlit_extraction_region): region_sizes[i] pixel indices for source i,
 * all of them one after another in region_pixels (pixel_count in all).
 * The residual is made from the map and the regions as sunlit_detect makes
 * it, so it equals the detection's bit for bit, and so do the sources
 * (copied), the regions (in the order given), the segment means and
 * everything built on them: sunlit_analyze, sunlit_environment_create,
 * the corrections. The sources are taken as given, after these checks:
 *   - source_count in [0, params.max_sources] (0: a detection that found
 *     nothing; the residual is the map); sources, region_sizes and
 *     region_pixels may be NULL only when they hold nothing; each element
 *     of `sources` set by sunlit_source_init (the first one's size is the
 *     stride);
 *   - region_sizes[i] >= 1 (a region holds its seed) and equal to
 *     sources[i].pixels; the sizes add up to pixel_count;
 *   - every index in [0, width * height), and none twice, within a region
 *     or across regions (regions are disjoint);
 *   - every field of every source a number (no NaN), all finite except the
 *     illuminances when the map's nits_per_unit made them overflow;
 *     direction of unit length (1e-9), elevation_deg in [-90, 90],
 *     azimuth_deg in [0, 360), radii in [0, 180], solid_angle_sr equal
 *     (1e-9 relative) to the solid angle of the region's pixels,
 *     illuminance_normal_lx the luminance of irradiance_rgb times the map's
 *     nits_per_unit (1e-12 relative: a map of another scale is refused),
 *     the flags 0 or 1, at most one is_sun, illuminance_normal_lx not
 *     increasing from one source to the next;
 *   - the map as sunlit_detect takes it: at least 4 x 2 pixels, at least
 *     one valid pixel.
 * Each failure is SUNLIT_ERROR_INVALID_ARGUMENT with a message naming the
 * source, the field or the index (SUNLIT_ERROR_OUT_OF_MEMORY when memory
 * runs out); *out is then left untouched. On success *out receives a new
 * extraction the caller destroys; it does not refer to the map or the
 * arrays afterwards. Memory: one byte per map pixel of the rows the
 * regions reach during the call, 20 bytes per region pixel after it.
 * Thread-safe; reads its inputs only. */
SUNLIT_API sunlit_status sunlit_extraction_create(const sunlit_image *map,
                                                  const sunlit_detect_params *params,
                                                  const sunlit_source *sources, int source_count,
                                                  const int64_t *region_sizes,
                                                  const int64_t *region_pixels,
                                                  int64_t pixel_count, sunlit_extraction **out);

/* The 16 segment means (2 rings of elevation [0,45) and [45,90] degrees by 8
 * sectors of 45 degrees of u, ring-major, u from 0), in map units, that the
 * thresholds were derived from. means must hold 16 doubles. */
SUNLIT_API sunlit_status sunlit_extraction_segment_means(const sunlit_extraction *extraction,
                                                         double means[16]);

/* Write a picture of the panorama (tone-mapped, 8-bit) with the 45 degree
 * segments, each region tinted and each source marked, like the paper's
 * figures 2 and 5; format from the extension (.png advised). Atomic. */
SUNLIT_API sunlit_status sunlit_extraction_write_overlay(const sunlit_extraction *extraction,
                                                         const sunlit_image *map,
                                                         const char *path);

/* ---- analysis (module analyze; paper section 3) -------------------------- */

/* Warning flags of an analysis; sunlit_warning_text() names each. */
typedef enum sunlit_warning {
    SUNLIT_WARN_NOT_2_TO_1 = 1 << 0,        /* width != 2 * height */
    /* Pixels of negative luminance: counted; a source takes those within R
     * of its seed (codec ringing), every other sum leaves them out. */
    SUNLIT_WARN_NEGATIVE_PIXELS = 1 << 1,
    SUNLIT_WARN_NONFINITE_PIXELS = 1 << 2,  /* NaN or Inf: counted, kept out */
    SUNLIT_WARN_CLIPPED_SOURCE = 1 << 3,    /* a source sits on a plateau */
    SUNLIT_WARN_NO_SOURCE = 1 << 4,         /* nothing bright enough was found */
    SUNLIT_WARN_LOW_DYNAMIC_RANGE = 1 << 5, /* below the paper's ranges */
    SUNLIT_WARN_NITS_ASSUMED = 1 << 6,      /* nits_per_unit defaulted to 1 */
    /* sun:sky ratio below 90% of the IES clear-sky ratio at the sun's
     * elevation (below 1 when no source is taken as the sun) */
    SUNLIT_WARN_SUN_UNDERESTIMATED = 1 << 7,
    /* A source's colour is far from any daylight or lamp colour (see
     * sunlit_source.colour_plausible): lamps use daylight_rgb instead. */
    SUNLIT_WARN_IMPLAUSIBLE_COLOUR = 1 << 8,
    /* Pixels with negative channels but non-negative luminance (lossy
     * codecs, cube-map conversions): counted, their negative channels
     * clamped to 0, and used. */
    SUNLIT_WARN_CLAMPED_CHANNELS = 1 << 9,
    SUNLIT_WARN_LOW_DYNAMIC_RANGE_FILE = 1 << 10, /* 8-bit or sRGB file, see file info */
    SUNLIT_WARN_PARTIAL_DATA_WINDOW = 1 << 11,    /* data window != display window */
    /* With a known scale (not SUNLIT_NITS_DEFAULT): a source brighter at
     * normal incidence, or a sky giving more on a horizontal plane, than the
     * sun outside the atmosphere at perihelion (IES 127.5 klx x 1.034): the
     * map's nits_per_unit is wrong. */
    SUNLIT_WARN_SUN_ABOVE_EXTRATERRESTRIAL = 1 << 12,
    SUNLIT_WARN_SKY_ABOVE_EXTRATERRESTRIAL = 1 << 13
} sunlit_warning;

/* The paper's verdict from the floored dynamic range (section 3). The floor
 * is 1 cd/m^2, so the range means something only in absolute units: when
 * nits_per_unit was only assumed (SUNLIT_NITS_DEFAULT) the verdict is
 * SUNLIT_VERDICT_NEEDS_CALIBRATION instead. */
typedef enum sunlit_verdict {
    SUNLIT_VERDICT_LOW_RANGE = 0,     /* < 1e5: the sun or sky is clipped or missing */
    SUNLIT_VERDICT_PARTLY_CLOUDY = 1, /* >= 1e5: enough for a partly cloudy sky */
    /* >= 1e6: enough for a visible sun; also an unclipped sun whose peak
     * is at least 3e7 cd/m^2 (a real solar disc, even a low one spread over
     * the pixels of a 1K map), whatever the range */
    SUNLIT_VERDICT_VISIBLE_SUN = 2,
    /* No absolute scale: no judgement (see implied_nits_per_unit). */
    SUNLIT_VERDICT_NEEDS_CALIBRATION = 3
} sunlit_verdict;

typedef struct sunlit_analysis {
    size_t size; /* sizeof(sunlit_analysis), set by its _init */
    int width, height;
    double nits_per_unit;
    sunlit_nits_source nits_source;
    double max_luminance;            /* cd/m^2 */
    double min_positive_luminance;   /* cd/m^2, smallest value > 0 */
    double dynamic_range;            /* max / min_positive */
    double dynamic_range_floored;    /* max / min, values under 1 cd/m^2 set to 1 */
    double sources_illuminance_h;    /* lux on a horizontal plane, all sources */
    double sky_illuminance_h;        /* lux from the residual upper hemisphere */
    double sun_sky_ratio;            /* sources / sky (0 with no source, +inf over a black sky) */
    int source_count;
    /* Invalid pixels: negative luminance, NaN, +-Inf (a pixel with both NaN
     * and Inf channels counts as NaN). */
    int64_t negative_pixels, nan_pixels, inf_pixels;
    sunlit_verdict verdict;
    unsigned warnings;               /* sunlit_warning flags */
    /* Fields appended after the first release. */
    /* Valid pixels that had negative channels, clamped to 0 and used. */
    int64_t clamped_pixels;
    /* The scale the map implies, cd/m^2 per unit: the IES clear-sky direct
     * normal illuminance E_dn at the sun's elevation (sunlit_daylight_compute,
     * mean Earth-Sun distance) over the sun's normal illuminance in map units
     * (luminance of irradiance_rgb). From the source with is_sun when it is
     * unclipped and above the horizon; 0 otherwise. Reported whatever the
     * map's own scale; applying it is the caller's choice. */
    double implied_nits_per_unit;
} sunlit_analysis;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_analysis_init(sunlit_analysis *value);

/* Analyse a map and its extraction (from sunlit_detect on the same map).
 * The sky's illuminance is summed from the residual's own pixels. Fails
 * with SUNLIT_ERROR_INVALID_ARGUMENT when the map has no valid pixel.
 * Thread-safe on distinct outputs; reads map and extraction only. */
SUNLIT_API sunlit_status sunlit_analyze(const sunlit_image *map,
                                        const sunlit_extraction *extraction,
                                        sunlit_analysis *out);

/* A stable lower-case identifier for one warning flag ("clipped_source"),
 * for JSON and scripts; static storage. */
SUNLIT_API const char *sunlit_warning_name(sunlit_warning warning);
/* A short English sentence for one warning flag; static storage. */
SUNLIT_API const char *sunlit_warning_text(sunlit_warning warning);
/* "low_range", "partly_cloudy", "visible_sun", "needs_calibration"; static
 * storage. */
SUNLIT_API const char *sunlit_verdict_name(sunlit_verdict verdict);

/* Horizontal illuminance (lux) of the upper hemisphere of a map, excluding
 * NaN, Inf and pixels of negative luminance, with the negative channels of
 * the other pixels clamped to 0 (the rule of docs/detection.md, "Which
 * pixels count"): E = sum L cos(theta) dw (paper section 3). */
SUNLIT_API sunlit_status sunlit_image_horizontal_illuminance(const sunlit_image *map,
                                                             double *lux);

/* ==== modules added by later work append their sections below ============ */

/* ---- CIE general sky and IES daylight (module sky) ------------------------ */

/* The CIE standard general sky (CIE S 011/E:2003 = ISO 15469:2004; Darula &
 * Kittler 2002): 15 relative luminance distributions, numbered 1..15, each a
 * gradation function phi(Z) = 1 + a exp(b / cos Z) times an indicatrix
 * f(chi) = 1 + c (exp(d chi) - exp(d pi/2)) + e cos^2 chi, normalised to the
 * zenith: L(dir) / L_z = f(chi) phi(Z) / (f(Z_s) phi(0)). Z is the zenith
 * angle of the direction, Z_s that of the sun, chi the angle between them. */
#define SUNLIT_CIE_SKY_TYPE_COUNT 15

/* The number of CIE sky types, 15. Thread-safe, pure. */
SUNLIT_API int sunlit_cie_sky_type_count(void);

/* The standard's (a, b, c, d, e) of `type` (1..15) into abcde[5], and its
 * English description (static storage) into *description; either output may
 * be NULL. SUNLIT_ERROR_INVALID_ARGUMENT for a type outside 1..15.
 * Thread-safe, pure. */
SUNLIT_API sunlit_status sunlit_cie_sky_parameters(int type, double abcde[5],
                                                   const char **description);

/* L / L_z, the luminance of the CIE sky `type` in world direction
 * `direction` (Z up; need not be unit length, must not be zero) relative to
 * the zenith luminance, for a sun at sun_elevation_deg above the horizon
 * (-90..90; a sun below the horizon is allowed, the formulas stay finite)
 * and sun_azimuth_deg (from north, +Y, towards east, +X). Dimensionless;
 * exactly 1 at the zenith. The model covers the upper hemisphere only:
 * directions at or below the horizon give phi = 1 at the horizon itself
 * (the limit of exp(b / cos Z) for b < 0) and 0 strictly below it.
 * Thread-safe, pure. */
SUNLIT_API sunlit_status sunlit_cie_relative_luminance(int type, double sun_elevation_deg,
                                                       double sun_azimuth_deg,
                                                       const double direction[3],
                                                       double *relative);

/* The horizontal illuminance of the relative sky, in steradians:
 * I = integral over the upper hemisphere of (L / L_z) cos(theta) d(omega),
 * so that a sky of zenith luminance L_z cd/m^2 gives E = L_z * I lux.
 * Independent of the sun's azimuth. Computed by nested adaptive
 * Gauss-Kronrod quadrature to a relative accuracy of about 1e-11, in a few
 * milliseconds. Thread-safe, pure. */
SUNLIT_API sunlit_status sunlit_cie_horizontal_integral(int type, double sun_elevation_deg,
                                                        double *integral_sr);

/* The zenith luminance (cd/m^2) that makes the CIE sky `type` give the
 * horizontal sky illuminance e_sky_horizontal_lx (lux, >= 0):
 * L_z = E / sunlit_cie_horizontal_integral(). Thread-safe, pure. */
SUNLIT_API sunlit_status sunlit_cie_zenith_luminance(int type, double sun_elevation_deg,
                                                     double e_sky_horizontal_lx,
                                                     double *zenith_nits);

/* The sky conditions of the IES daylight availability formulas (IES RP-21
 * 1984, Gillette; IESNA Lighting Handbook). Values are pinned. */
typedef enum sunlit_sky_condition {
    SUNLIT_SKY_CLEAR = 0,
    SUNLIT_SKY_PARTLY_CLOUDY = 1,
    SUNLIT_SKY_OVERCAST = 2 /* the sun is not seen: no direct component */
} sunlit_sky_condition;

/* "clear", "partly_cloudy", "overcast"; NULL for an unknown value. Static
 * storage, thread-safe. */
SUNLIT_API const char *sunlit_sky_condition_name(sunlit_sky_condition condition);

/* Absolute daylight levels from the IES formulas (docs/sky.md has every
 * formula and its source). Illuminances in lux. */
typedef struct sunlit_daylight {
    size_t size; /* sizeof(sunlit_daylight), set by its _init */
    double sun_elevation_deg;       /* as given */
    int day_of_year;                /* as given; 0 = mean Earth-Sun distance */
    sunlit_sky_condition condition; /* as given */
    double eccentricity_factor;     /* (r0/r)^2, 1 + 0.034 cos(2 pi (J - 2) / 365) */
    double e_extraterrestrial_lx;   /* 127.5 klx * eccentricity_factor */
    double air_mass;                /* Kasten & Young 1989, zenith clamped to 90 deg */
    double e_direct_normal_lx;      /* E_xn exp(-c m); 0 with the sun below the horizon */
    double e_direct_horizontal_lx;  /* e_direct_normal_lx * sin(h) */
    double e_sky_horizontal_lx;     /* A + B sin(h)^C; 0 with the sun below the horizon */
    double e_global_horizontal_lx;  /* direct + sky on the horizontal plane */
    double ratio;                   /* direct_h / sky_h; 0 when the sky is 0 */
} sunlit_daylight;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_daylight_init(sunlit_daylight *value);

/* Kasten & Young (1989) relative optical air mass for a zenith angle in
 * degrees: m = 1 / (cos z + 0.50572 (96.07995 - z)^-1.6364). 1.0 at z = 0,
 * about 37.9 at z = 90; zenith angles below 0 are taken as 0 and above 90 as
 * 90 (the formula has a pole at 96.08 deg, and below the horizon the sun's
 * path is not through the air column it models). Thread-safe, pure. */
SUNLIT_API double sunlit_air_mass(double zenith_deg);

/* The Earth-Sun distance correction (r0/r)^2 for day of year J (1..366):
 * 1 + 0.034 cos(2 pi (J - 2) / 365) (the IES handbook's form); J = 0 gives
 * exactly 1 (mean distance). Other values are clamped to 0..366.
 * Thread-safe, pure. */
SUNLIT_API double sunlit_eccentricity_factor(int day_of_year);

/* Daylight levels for a sun at sun_elevation_deg (-90..90) on day_of_year
 * (0 = mean distance, else 1..366) under `condition`. Below the horizon
 * (h < 0) the IES formulas do not apply and every illuminance is 0 (twilight
 * is outside the model). Thread-safe, pure. */
SUNLIT_API sunlit_status sunlit_daylight_compute(double sun_elevation_deg, int day_of_year,
                                                 sunlit_sky_condition condition,
                                                 sunlit_daylight *out);

/* A physically scaled equirectangular sky in cd/m^2. */
typedef struct sunlit_sky_render_params {
    size_t size; /* sizeof(sunlit_sky_render_params), set by its _init */
    int width;                     /* pixels, even, 8..65536; height = width / 2 */
    int cie_type;                  /* 1..15 */
    double sun_elevation_deg;      /* -90..90 */
    double sun_azimuth_deg;        /* from north (+Y) towards east (+X), world */
    int day_of_year;               /* 0 = mean distance, else 1..366 */
    sunlit_sky_condition condition;/* sets the absolute levels (IES) */
    int include_sun;               /* 1: draw the disc carrying E_dn */
    double sun_angular_radius_deg; /* (0, 5]; the real sun's 0.2665 */
    /* The Z rotation (degrees, right-handed about +Z) the panorama will be
     * shown with, as in Blender's Mapping node of type Point, which rotates
     * the lookup vector: image direction = Rz(rotation) * world direction.
     * The sky is drawn at image azimuth = world azimuth - hdri_rotation_deg,
     * so once shown that way the sun sits at sun_azimuth_deg in the world. */
    double hdri_rotation_deg;
    /* Ground luminance = ground_albedo * E_global_h / pi: a Lambertian ground
     * lit by the model's sun and sky (an assumption, not part of the CIE
     * standard), 0..1. */
    double ground_albedo;
    /* Sky samples per pixel are supersampling^2 (stratified, equal solid
     * angle), 1..16; pixels within a few degrees of the sun take 4x as
     * many per axis. */
    int supersampling;
    int threads;                   /* 0 = one per online processor, else 1..64 */
} sunlit_sky_render_params;

/* Defaults: width 1024, cie_type 12 (CIE standard clear sky), sun 45 deg
 * elevation at azimuth 180, day_of_year 0, SUNLIT_SKY_CLEAR, include_sun 1,
 * sun_angular_radius_deg 0.2665, hdri_rotation_deg 0, ground_albedo 0.2,
 * supersampling 4 (bench/bench_sky.c measures the choice), threads 0. */
SUNLIT_API void sunlit_sky_render_params_init(sunlit_sky_render_params *params);

/* What a render used and what its map holds. */
typedef struct sunlit_sky_render_info {
    size_t size; /* sizeof(sunlit_sky_render_info), set by its _init */
    double zenith_luminance_nits;  /* L_z of the CIE distribution */
    double ground_luminance_nits;  /* the lower hemisphere's constant */
    double sun_luminance_nits;     /* E_dn / (solid angle of the disc), 0 without sun */
    double sun_solid_angle_sr;     /* 2 pi (1 - cos r) */
    /* The disc's solid angle as rasterised (sum of pixel coverage times
     * pixel solid angle) before the luminance is renormalised to E_dn: how
     * well the coverage sub-grid resolved the disc. */
    double sun_drawn_solid_angle_sr;
    double sun_direction_image[3]; /* unit, in the panorama's own frame */
    int64_t sun_pixels;            /* pixels the disc touches */
    /* Measured on the written floats: sum over the disc's pixels of the
     * sun's share of L times the pixel's solid angle (lux; the irradiance at
     * normal incidence, cosines inside the disc being 1 to 1.1e-5). */
    double map_sun_irradiance_lx;
} sunlit_sky_render_info;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_sky_render_info_init(sunlit_sky_render_info *value);

/* Render the sky of params (NULL = defaults) into a new width x width/2 map
 * *out (caller destroys) in cd/m^2: nits_per_unit is 1 and marked as known
 * (SUNLIT_NITS_CALLER), so sunlit_image_write_exr records whiteLuminance 1.
 * Pixels are grey (R = G = B = L): the CIE standard defines luminance only.
 * Sky pixels are the solid-angle mean of L_z * L/L_z over the pixel; the sun
 * disc (uniform, radius sun_angular_radius_deg) is added on top, its pixel
 * coverage computed on thin elevation strips (exact in azimuth) and its
 * luminance renormalised so the map carries
 * exactly E_dn at normal incidence (the whole disc is drawn, also a part
 * that dips below the horizon). info may be NULL; daylight (may be NULL)
 * receives the IES levels the map was scaled to (sunlit_daylight_compute of
 * the params' sun elevation, day and condition). Both, when given, must
 * have their size set by their _init. Runs on the library's default pool
 * (params->threads 0) or on a pool of params->threads threads made for the
 * call; thread-safe (no shared state). */
SUNLIT_API sunlit_status sunlit_sky_render(const sunlit_sky_render_params *params,
                                           sunlit_image **out,
                                           sunlit_sky_render_info *info,
                                           sunlit_daylight *daylight);

/* The same render on the device's threads: params->threads must be 0 (the
 * device decides). The map is bit for bit that of sunlit_sky_render, for
 * any thread count (each pixel is computed alone, rows are handed out in
 * chunks of 4). A failure is recorded on the device as well as on this
 * thread. Thread-safe; concurrent renders on one device take turns on its
 * pool. */
SUNLIT_API sunlit_status sunlit_sky_render_on(sunlit_device *device,
                                              const sunlit_sky_render_params *params,
                                              sunlit_image **out,
                                              sunlit_sky_render_info *info,
                                              sunlit_daylight *daylight);

/* ---- tabular BRDFs (module brdf) ----------------------------------------- */

/* An isotropic RGB BRDF held as a table over the paper's coordinates
 * (fig. 1), the "specular" system of Integra's DDR files:
 *
 *   Local frame: the normal n = +z; directions point away from the surface
 *   (w_i towards the light, w_o towards the viewer). With
 *   w_i = (sin s, 0, cos s) (the table is isotropic, so the azimuth of w_i
 *   does not matter and is taken as 0):
 *     sigma s  angle between w_i and n, [0, 90] degrees;
 *     r        = (-sin s, 0, cos s), the mirror direction of w_i;
 *     theta t  angle between r and w_o, [0, 180] degrees;
 *     phi f    rotation of w_o about r, [0, 360) degrees, measured from the
 *              plane of incidence on the side of the normal (phi = 0 turns
 *              r towards n) towards +y:
 *              w_o = cos t r + sin t (cos f (cos s, 0, sin s) + sin f (0, 1, 0)).
 *   For another incidence azimuth everything turns with it about n.
 *   At theta = 0 phi is undefined: the table is evaluated there with the
 *   phi-average of its first theta row, so it is continuous across r.
 *
 * The table stores pi * f_r, as the paper does (a white Lambertian surface
 * stores 1; reflected radiance L_o = (1/pi) Int (pi f_r) L_i cos dw). Axes
 * need not be uniform (dense near theta = 0 for glossy lobes); evaluation is
 * trilinear in (sigma, theta, phi), clamped outside the sigma and theta
 * ranges. A phi axis that ends at or below 180 degrees declares plane
 * symmetry (phi and 360 - phi hold the same value, true of every isotropic
 * BRDF); a longer one is periodic over 360 degrees. Values are 0 when w_i or
 * w_o is below the surface (z <= 0). */
typedef struct sunlit_brdf sunlit_brdf;

typedef enum sunlit_brdf_axis {
    SUNLIT_BRDF_AXIS_SIGMA = 0,
    SUNLIT_BRDF_AXIS_THETA = 1,
    SUNLIT_BRDF_AXIS_PHI = 2
} sunlit_brdf_axis;

/* A new table with the given axes, in degrees, strictly increasing: sigma in
 * [0, 90] (n_sigma >= 1), theta in [0, 180] (n_theta >= 2), phi in [0, 360]
 * (n_phi >= 1; see above for the symmetric and periodic forms). Each axis
 * holds at most 4096 values and the table at most 2^26 nodes. Values start
 * at 0. The arrays are copied. */
SUNLIT_API sunlit_status sunlit_brdf_create(int n_sigma, const double *sigma_deg, int n_theta,
                                            const double *theta_deg, int n_phi,
                                            const double *phi_deg, sunlit_brdf **out);

/* Release the caller's reference (sunlit_brdf_release); NULL is a no-op. */
SUNLIT_API void sunlit_brdf_destroy(sunlit_brdf *brdf);

/* Reference counting, as for images: a table starts with its creator's
 * reference; retain adds one, release (= destroy) drops one and frees the
 * table at 0. A scene that uses a table retains it, so the caller may
 * destroy its handle early. Atomic counts: thread-safe on any table. A
 * shared table is read-only by contract: no set_value, set_values or
 * prepare while another holder has it. NULL is a no-op. */
SUNLIT_API void sunlit_brdf_retain(sunlit_brdf *brdf);
SUNLIT_API void sunlit_brdf_release(sunlit_brdf *brdf);

/* The number of references held (0 for NULL); for tests and diagnostics. */
SUNLIT_API int sunlit_brdf_reference_count(const sunlit_brdf *brdf);

/* The library's default axes for n_sigma x n_theta x n_phi nodes (each
 * >= 2): sigma over [0, 90] with node k at 90 sin(90 k / (n-1)) degrees
 * (dense near grazing incidence), theta quadratic over [0, 180] (node k
 * at 180 (k / (n-1))^2 degrees: dense near the mirror direction, where
 * glossy lobes live), phi uniform over [0, 180] (plane symmetry). The
 * caller's arrays must hold n_sigma, n_theta and n_phi doubles. */
SUNLIT_API sunlit_status sunlit_brdf_default_axes(int n_sigma, int n_theta, int n_phi,
                                                  double *sigma_deg, double *theta_deg,
                                                  double *phi_deg);

/* Number of nodes of an axis (0 for a NULL handle or an unknown axis). */
SUNLIT_API int sunlit_brdf_axis_size(const sunlit_brdf *brdf, sunlit_brdf_axis axis);
/* Copy an axis, degrees, into values[capacity]; *count receives its size.
 * values may be NULL for a size query. */
SUNLIT_API sunlit_status sunlit_brdf_axis_values(const sunlit_brdf *brdf, sunlit_brdf_axis axis,
                                                 double *values, int capacity, int *count);

/* Bytes of memory the table and its sampling tables take. */
SUNLIT_API size_t sunlit_brdf_memory_bytes(const sunlit_brdf *brdf);

/* The largest node value a table takes (pi * f_r, 1/sr times pi): 1e100.
 * Far beyond any surface (a mirror tabulated at 0.01 degree has pi f_r of
 * about 1e8), and small enough that the interpolation, the albedo
 * quadrature and the sampling tables' sums of up to 2^26 nodes stay finite
 * (DBL_MAX itself overflows the first sum, which made NaN). Larger values
 * are refused by set_value, set_values and the DDR and MERL readers. */
#define SUNLIT_BRDF_MAX_VALUE 1e100

/* Node values, pi * f_r per RGB channel (finite, 0..SUNLIT_BRDF_MAX_VALUE). set_value leaves the
 * sampling tables stale until sunlit_brdf_prepare(); set_values replaces
 * every node (n_sigma * n_theta * n_phi * 3 doubles, order
 * [sigma][theta][phi][rgb]) and prepares. Not thread-safe on the handle. */
SUNLIT_API sunlit_status sunlit_brdf_set_value(sunlit_brdf *brdf, int i_sigma, int i_theta,
                                               int i_phi, const double rgb[3]);
SUNLIT_API sunlit_status sunlit_brdf_get_value(const sunlit_brdf *brdf, int i_sigma,
                                               int i_theta, int i_phi, double rgb[3]);
SUNLIT_API sunlit_status sunlit_brdf_set_values(sunlit_brdf *brdf, const double *rgb,
                                                size_t count);

/* Build the importance-sampling tables from the current values (see
 * sunlit_brdf_sample). Loaders, bake and set_values call it. Cost: about
 * n_sigma * 64 * 64 * 9 evaluations. */
SUNLIT_API sunlit_status sunlit_brdf_prepare(sunlit_brdf *brdf);

/* pi * f_r (RGB) for unit directions w_i, w_o in the local frame (n = +z),
 * interpolated; 0 when either is below the surface. brdf must be a valid
 * handle. Thread-safe (const). */
SUNLIT_API void sunlit_brdf_evaluate(const sunlit_brdf *brdf, const double wi[3],
                                     const double wo[3], double rgb[3]);
/* The same in table coordinates, degrees (0 where w_o is below the surface). */
SUNLIT_API void sunlit_brdf_evaluate_angles(const sunlit_brdf *brdf, double sigma_deg,
                                            double theta_deg, double phi_deg, double rgb[3]);

/* The coordinate transform (degrees). to_angles: w_i, w_o non-zero (need
 * not be unit); sigma is clamped to [0, 90] for w_i below the surface;
 * phi in [0, 360), 0 at theta = 0. from_angles: unit w_i (azimuth 0) and
 * w_o. Pure, thread-safe. */
SUNLIT_API void sunlit_brdf_directions_to_angles(const double wi[3], const double wo[3],
                                                 double *sigma_deg, double *theta_deg,
                                                 double *phi_deg);
SUNLIT_API void sunlit_brdf_angles_to_directions(double sigma_deg, double theta_deg,
                                                 double phi_deg, double wi[3], double wo[3]);

/* Importance sampling of w_o for a given w_i (unit, local frame): (u1, u2)
 * uniform in [0, 1). The density is piecewise constant per unit solid angle
 * over the table's (theta, phi) cells (refined to at least 64 x 64), in
 * proportion to the luminance of pi f_r times cos(theta_o), built per sigma
 * node; between two sigma nodes one is chosen with its linear interpolation
 * weight and pdf_w is the same mixture, so sample and pdf agree exactly.
 * Output: w_o (unit; may lie below the surface, where value is 0), pdf_w
 * (per steradian) and value = pi f_r (RGB) at (w_i, w_o); the Monte Carlo
 * weight is value * cos(theta_o) / (pi * pdf_w). For w_i below the surface
 * *pdf_w = 0 and value = 0 (no sample). Fails with
 * SUNLIT_ERROR_INVALID_ARGUMENT if values changed since the last prepare.
 * Thread-safe (const). */
SUNLIT_API sunlit_status sunlit_brdf_sample(const sunlit_brdf *brdf, const double wi[3],
                                            double u1, double u2, double wo[3], double *pdf_w,
                                            double rgb[3]);
/* The density sunlit_brdf_sample draws w_o with, per steradian. */
SUNLIT_API sunlit_status sunlit_brdf_pdf(const sunlit_brdf *brdf, const double wi[3],
                                         const double wo[3], double *pdf_w);

/* Directional-hemispherical reflectance (albedo) per channel for incidence
 * sigma_deg: (1/pi) Int (pi f_r) cos(theta_o) dw_o, by a quadrature over
 * (theta, phi) about the mirror direction with the horizon cut exactly
 * (about 256 x 128 evaluations). An energy-conserving table has albedo <= 1.
 * Thread-safe. */
SUNLIT_API sunlit_status sunlit_brdf_albedo(const sunlit_brdf *brdf, double sigma_deg,
                                            double rgb[3]);

/* Relative RMS violation of Helmholtz reciprocity, f(w_i, w_o) vs
 * f(w_o, w_i), over a fixed set of direction pairs of the upper hemisphere
 * (luminance; 0 for an exactly reciprocal table):
 * sqrt(sum (a - b)^2 / sum ((a + b) / 2)^2). Thread-safe. */
SUNLIT_API sunlit_status sunlit_brdf_reciprocity_error(const sunlit_brdf *brdf,
                                                       double *error);

/* Read an Integra DDR file (text; the specular coordinate system; values
 * pi * BRDF). Supported: TypeSym ASymmetrical (isotropic) and
 * PlaneSymmetrical, TypeColorModel RGB, BW and spectral (converted to
 * linear Rec.709 RGB through the CIE 1931 observer, white = flat spectrum),
 * TypeData Luminance Absolute and Intensity Absolute (kbdf factors
 * applied). Refused with SUNLIT_ERROR_UNSUPPORTED: anisotropic (psi with
 * more than one value, "ASymmetrical 4D"), AxiSymmetrical, DirSymmetrical,
 * Relative data, sigmaT offsets. Malformed input fails with
 * SUNLIT_ERROR_FORMAT and a message naming the file, the line and what was
 * expected. The table is prepared for sampling. */
SUNLIT_API sunlit_status sunlit_brdf_load_ddr(const char *path, sunlit_brdf **out);

/* Write a DDR file readable by sunlit_brdf_load_ddr and by libbsdf: RGB,
 * Luminance Absolute, PlaneSymmetrical or ASymmetrical after the phi axis,
 * values with 9 significant digits (a round trip within 5e-9 relative).
 * Atomic: written beside the destination and renamed over it. */
SUNLIT_API sunlit_status sunlit_brdf_save_ddr(const sunlit_brdf *brdf, const char *path);

/* Read a MERL BRDF database file (Matusik et al. 2003: three int32 sizes,
 * 90 x 90 x 180 by default, then 3 x n doubles R, G, B in the half/difference
 * parametrisation of Rusinkiewicz 1998 with the square-root theta_h index,
 * channel scales 1/1500, 1.15/1500, 1.66/1500) and resample it into a table
 * with sunlit_brdf_default_axes(n_sigma, n_theta, n_phi), interpolating the
 * MERL grid linearly. Negative samples (MERL's marker of unmeasured cells)
 * count as 0; NaN or Inf, a size that does not match the file, or sizes
 * outside [1, 1024] fail with SUNLIT_ERROR_FORMAT naming the file and
 * offset. */
SUNLIT_API sunlit_status sunlit_brdf_load_merl(const char *path, int n_sigma, int n_theta,
                                               int n_phi, sunlit_brdf **out);

/* Analytic models baked into tables (see docs/brdf.md for the formulas). */
typedef enum sunlit_brdf_model {
    /* pi f_r = albedo_rgb: Lambert 1760. */
    SUNLIT_BRDF_LAMBERT = 0,
    /* GGX microfacets (Walter et al. 2007, "Microfacet models for refraction
     * through rough surfaces", eq. 33) with Smith height-correlated masking
     * (Heitz 2014, "Understanding the masking-shadowing function", eq. 99)
     * and the exact Fresnel reflectance of a conductor of complex index
     * n + i k per channel (n = k = 0 gives a perfect reflector, F = 1). */
    SUNLIT_BRDF_GGX_CONDUCTOR = 1,
    /* The same with the Fresnel reflectance of a dielectric of index ior:
     * reflection only (an opaque coat). */
    SUNLIT_BRDF_GGX_DIELECTRIC = 2,
    /* A layered car paint after Ershov et al. 2001 ("Simulation of light
     * reflection from paint layers") and the AxF CPA2 model: a GGX clear
     * coat of index coat_ior over a base seen through it (Fresnel
     * transmission in and out, directions refracted) made of a Lambertian
     * colour and flakes, a GGX lobe of flake_roughness about the refracted
     * mirror direction; pearlescent flakes change colour from flake_rgb
     * (flake facing the light) to flake_rgb_far with the angle. */
    SUNLIT_BRDF_CAR_PAINT = 3
} sunlit_brdf_model;

typedef struct sunlit_brdf_model_params {
    size_t size; /* sizeof(sunlit_brdf_model_params), set by its _init */
    sunlit_brdf_model model;
    double albedo_rgb[3];  /* LAMBERT; CAR_PAINT: the base colour */
    double roughness;      /* GGX alpha (= perceptual roughness^2), > 0 */
    double ior_n[3];       /* GGX_CONDUCTOR: real part of the index per channel */
    double ior_k[3];       /* GGX_CONDUCTOR: imaginary part (extinction) */
    double ior;            /* GGX_DIELECTRIC: index of refraction (> 1) */
    double coat_ior;       /* CAR_PAINT: clear coat index */
    double coat_roughness; /* CAR_PAINT: clear coat GGX alpha */
    double flake_rgb[3];   /* CAR_PAINT: flake reflectance */
    double flake_rgb_far[3]; /* CAR_PAINT: pearlescent colour at 90 degrees */
    double flake_roughness;  /* CAR_PAINT: GGX alpha of the flake normals */
    double flake_weight;     /* CAR_PAINT: fraction of the base covered, [0, 1] */
    int pearlescent;         /* CAR_PAINT: 0 metallic, 1 pearlescent */
} sunlit_brdf_model_params;

/* Defaults: LAMBERT, albedo 0.8 grey; roughness 0.2; ior_n/k of gold at
 * R, G, B (0.18, 0.42, 1.37 / 3.42, 2.35, 1.77); ior 1.5; coat_ior 1.5,
 * coat_roughness 0.03; flake_rgb (0.9, 0.9, 0.9), flake_rgb_far
 * (0.2, 0.5, 0.9); flake_roughness 0.25; flake_weight 0.4; metallic; base
 * colour for CAR_PAINT from albedo_rgb. */
SUNLIT_API void sunlit_brdf_model_params_init(sunlit_brdf_model_params *params);

/* The model's pi f_r at unit directions (local frame), 0 below the surface.
 * Fails with SUNLIT_ERROR_INVALID_ARGUMENT on parameters out of range.
 * Thread-safe. */
SUNLIT_API sunlit_status sunlit_brdf_model_evaluate(const sunlit_brdf_model_params *params,
                                                    const double wi[3], const double wo[3],
                                                    double rgb[3]);

/* The model's albedo per channel at incidence sigma_deg, by the same
 * quadrature as sunlit_brdf_albedo at a finer resolution (1024 x 256).
 * Thread-safe. */
SUNLIT_API sunlit_status sunlit_brdf_model_albedo(const sunlit_brdf_model_params *params,
                                                  double sigma_deg, double rgb[3]);

/* A table of the model on sunlit_brdf_default_axes(n_sigma, n_theta, n_phi),
 * prepared for sampling. n_sigma = n_theta = n_phi = 0 takes the model's
 * default (sunlit_brdf_bake_default_nodes, declared with the materials). */
SUNLIT_API sunlit_status sunlit_brdf_bake(const sunlit_brdf_model_params *params, int n_sigma,
                                          int n_theta, int n_phi, sunlit_brdf **out);

/* ---- materials for backward path tracing (module material) --------------- */

/* A material: the BSDF a path tracer evaluates and samples at a hit, plus
 * the radiance it emits. Pure math: no I/O, no Embree.
 *
 * Frame: directions are unit vectors in the local shading frame, the
 * normal +z, given by the caller. wo points towards the camera (where the
 * path came from: backward tracing), wi towards the light (where it goes
 * next); both point away from the surface.
 *
 * Values: evaluate gives f_s(wi -> wo) |cos theta_i| per RGB channel, in
 * 1/sr times the cosine (f_s = f_r for reflection), without the delta
 * (mirror, smooth-glass) components, which only sampling reaches. Radiance
 * transported through a dielectric includes the 1/eta^2 of radiance
 * crossing an interface (Veach 1997, thesis, sec. 5.2). A tabular BRDF
 * (which stores pi f_r, the paper's convention) is converted to f_r at this
 * boundary, once.
 *
 * Sides: Lambert, conductor, table and coat are opaque and two-sided (for
 * wo.z < 0 the surface is seen from below and behaves the same way).
 * Dielectric: wo.z > 0 is outside (index 1), wo.z < 0 inside (index ior).
 * Thin glass is symmetric. Emission leaves the +z side only.
 *
 * Formulas and their sources: docs/rendering.md, "Materials". */
typedef struct sunlit_material sunlit_material;
/* A shading program (module shading, below): what drives a material's
 * inputs per hit. */
typedef struct sunlit_shader sunlit_shader;

typedef enum sunlit_material_type {
    /* f = color / pi (Lambert 1760); cosine-weighted sampling. */
    SUNLIT_MATERIAL_LAMBERT = 0,
    /* GGX microfacet conductor (Walter et al. 2007) with height-correlated
     * Smith masking (Heitz 2014) and visible-normal sampling (Heitz 2018);
     * Fresnel from the complex index ior_n + i ior_k, or Schlick's from
     * color as F0 when fresnel_schlick is set. roughness 0 = a mirror. */
    SUNLIT_MATERIAL_CONDUCTOR = 1,
    /* Dielectric interface of index ior, reflection and transmission:
     * roughness 0 = smooth (Fresnel-weighted delta mirror and refraction),
     * else rough (Walter et al. 2007, eq. 20, 21); tint_rgb tints the
     * transmitted light. */
    SUNLIT_MATERIAL_DIELECTRIC = 2,
    /* A thin sheet of glass of index ior: both interfaces and the internal
     * bounces summed, R = 2F / (1 + F), T = 1 - R (times tint), straight
     * through without offset (windows). */
    SUNLIT_MATERIAL_THIN_GLASS = 3,
    /* A dielectric coat of index ior and GGX roughness (0 = smooth) over
     * the opaque material `base`, which it attenuates by
     * (1 - E_c(wo)) (1 - E_c(wi)) tint, E_c the coat's directional albedo
     * (albedo scaling, Kulla & Conty 2017): energy-conserving. Over a
     * LAMBERT base also divided by 1 - E_avg, the coat's hemispherical
     * albedo (Kelemen & Szirmay-Kalos 2001): the light the coat returns to
     * the base, so that a base of albedo rho reflects E_c + (1 - E_c) rho in
     * all (white: exactly 1, as Cycles 4's Principled dielectric layer). */
    SUNLIT_MATERIAL_COAT = 4,
    /* (1 - mix_weight) base + mix_weight second. */
    SUNLIT_MATERIAL_MIX = 5,
    /* Black: emits emission_rgb and scatters nothing (lamps). */
    SUNLIT_MATERIAL_EMISSION = 6,
    /* The tabular BRDF `table` (shared, read-only; it must outlive the
     * material). Sampled through reciprocity (the table draws the outgoing
     * direction for a given incident one) when its
     * sunlit_brdf_reciprocity_error is below
     * SUNLIT_MATERIAL_TABLE_SWAP_TOLERANCE, else by an equal mixture of
     * cosine-weighted sampling and that swapped sampler (one-sample MIS,
     * balance heuristic). */
    SUNLIT_MATERIAL_TABLE = 7,
    /* Cycles 3.x Principled's diffuse (Burley 2012, "Physically-based
     * shading at Disney", with Cycles' retro-reflection term,
     * kernel/closure/bsdf_principled_diffuse.h): color_rgb, and roughness
     * the GGX alpha of the Principled's Roughness r (alpha = r^2; the
     * term uses r). Cosine-weighted sampling. */
    SUNLIT_MATERIAL_DISNEY_DIFFUSE = 8,
    /* base + mix_weight x second: Blender's Add Shader, and the lobes of
     * Cycles 3.x's Principled, which are added, not layered (so not
     * energy-conserving, as there). Sampled by each side's albedo. */
    SUNLIT_MATERIAL_ADD = 9,
    /* Cycles 3.x Principled's sheen (kernel/closure/bsdf_principled_sheen.h,
     * after Burley 2012, sec. 5.2: a grazing retro-reflection for cloth):
     * f = color_rgb (1 - wi.h)^5, h the half vector, with no 1/pi (as
     * Burley's and Cycles' sheen term, outside the diffuse's). Meant to be
     * added to a DISNEY_DIFFUSE (ADD, its weight the sheen); cosine-weighted
     * sampling. Appended in 0.3. */
    SUNLIT_MATERIAL_SHEEN_3X = 10
} sunlit_material_type;

/* CONDUCTOR's Fresnel (the fresnel_schlick field). */
typedef enum sunlit_fresnel_model {
    SUNLIT_FRESNEL_COMPLEX = 0,       /* exact, from ior_n + i ior_k */
    SUNLIT_FRESNEL_SCHLICK = 1,       /* Schlick's, F0 = color_rgb */
    /* Cycles 3.x Principled's specular: the dielectric Fresnel of index
     * `ior`, normalised to [0, 1], blending color_rgb (its cspec0) to
     * white (kernel/closure/bsdf_util.h, interpolate_fresnel_color). */
    SUNLIT_FRESNEL_PRINCIPLED_3X = 2
} sunlit_fresnel_model;

#define SUNLIT_MATERIAL_TABLE_SWAP_TOLERANCE 0.05

typedef struct sunlit_material_params {
    size_t size; /* set by sunlit_material_params_init */
    sunlit_material_type type;
    /* LAMBERT, DISNEY_DIFFUSE: albedo; CONDUCTOR with fresnel_schlick:
     * F0 (cspec0). [0, 1]. */
    double color_rgb[3];
    /* DIELECTRIC, THIN_GLASS: transmission tint; COAT: the coat's tint of
     * the base (absorption in the coat). [0, 1]. */
    double tint_rgb[3];
    double roughness;    /* GGX alpha: 0 (smooth) or [0.001, 1] */
    double ior;          /* DIELECTRIC, THIN_GLASS, COAT: (1, 4] */
    double ior_n[3];     /* CONDUCTOR: complex index, real part, [0, 100] */
    double ior_k[3];     /* CONDUCTOR: imaginary part (extinction), [0, 100] */
    int fresnel_schlick; /* CONDUCTOR: a sunlit_fresnel_model (1 Schlick from color_rgb, 0 complex) */
    /* COAT: the base (opaque); MIX, ADD: the first. Copied at create:
     * the caller may destroy them afterwards. */
    const sunlit_material *base;
    const sunlit_material *second; /* MIX, ADD */
    /* MIX: weight of second, [0, 1]; ADD: its scale, [0, 16] (a tinted
     * sheen's colour can pass 1). */
    double mix_weight;
    const sunlit_brdf *table;      /* TABLE: prepared; retained, not copied */
    double emission_rgb[3];        /* emitted radiance (any type), >= 0 */
    /* Inputs that vary over the surface (appended in 0.3; module shading):
     * the register of the tree's program (the root's `shader`) each field
     * reads per hit, or -1 for the constant above. Values are clamped at
     * the hit to the ranges above (colours and weights to [0, 1], an alpha
     * below 0.001 is smooth). A material with inputs but no program above
     * it renders its constants. */
    int color_input;      /* color_rgb, from .rgb */
    int tint_input;       /* tint_rgb, from .rgb */
    int roughness_input;  /* roughness (GGX alpha), from .x */
    int mix_weight_input; /* mix_weight, from .x (clamped to its type's range) */
    int emission_input;   /* emission_rgb, from .rgb (the root's) */
    /* The root's program (retained), which every node's inputs read. */
    const sunlit_shader *shader;
    /* The root's: the shading normal (world frame, e.g. a NORMAL_MAP op's
     * output; bent where it would reflect below the surface), and the
     * coverage .x in [0, 1] (1 opaque, 0 a hole: cut-outs and blended
     * glass; shadow rays pass it by 1 - coverage). -1: none. */
    int normal_input;
    int alpha_input;
    /* CONDUCTOR: 1 adds the light that scatters between microfacets more
     * than once (Cycles' Multiscatter GGX; energy compensation after
     * Turquin 2019, so a white rough metal reflects all the light at every
     * roughness), 0 single scattering only (Cycles' GGX). Appended in 0.3. */
    int multiscatter;
    /* COAT: how the coat passes light to its base. 0: reciprocal albedo
     * scaling, (1 - E_c(wo)) (1 - E_c(wi)) tint (above). 1: Cycles 4's
     * Principled layering (closure_layering_weight): the base keeps
     * 1 - max(reflection_tint) E_c(wo), the view direction's only (exact
     * energy balance at every angle; not reciprocal, as Cycles), and the
     * tint is Beer's law over the refracted path, tint^(1 / cos theta_t).
     * Appended in 0.3. */
    int coat_layering;
    /* COAT: the colour of the coat's own reflection (Principled v2's
     * Specular Tint), [0, 1]; default 1 (clear). Appended in 0.3. */
    double reflection_tint_rgb[3];
    /* The root's, with a normal_input: how diffuse lobes (LAMBERT,
     * DISNEY_DIFFUSE) under a bent normal are shadowed by the true surface,
     * as Cycles does against the bump terminator. 0 none; 1 Chiang,
     * Kutz, Burley 2019 ("Taming the Shadow Terminator", Cycles 2.90 to
     * 3.x's bump_shadowing_term); 2 Estevez, Kulla, Ortiz 2019 ("A
     * Microfacet-Based Shadowing Function to Solve the Bump Terminator
     * Problem", Cycles 4's, against the unperturbed shading normal).
     * Appended in 0.3. */
    int bump_shadowing;
    /* A node's own frame (appended in 0.3). CONDUCTOR, COAT (its own
     * reflection lobe): anisotropic GGX, the alpha along the tangent
     * roughness / anisotropy_aspect and across it roughness x
     * anisotropy_aspect (1 isotropic; Cycles' Principled: aspect
     * sqrt(1 - 0.9 anisotropic); its Glossy/Anisotropic BSDF: 1 / (1 - a)
     * for a >= 0, 1 + a below), in [0.01, 100]. The tangent is the
     * register tangent_input (world frame; a TANGENT op's output: Cycles'
     * Tangent node or Geometry > Tangent), which an aspect other than 1
     * needs, projected onto the plane of the node's normal and turned
     * about it by anisotropic_rotation (turns: 1 = 360 degrees; Blender's
     * Anisotropic Rotation, finite). Directional albedo tables (coat,
     * multiple scattering) take the mean alpha roughness, as Cycles'.
     * Outside a render (sunlit_material_evaluate and friends), where no
     * hit gives a tangent or a normal, the lobe is isotropic and in the
     * shading frame. */
    int tangent_input;
    double anisotropy_aspect;
    double anisotropic_rotation;
    /* LAMBERT, DISNEY_DIFFUSE, CONDUCTOR, DIELECTRIC, COAT (its own lobe
     * and the cosines of its layering): the node's own normal, the
     * register node_normal_input (world frame, facing the viewer, bent as
     * the root's normal_input is), in place of the shading normal: a BSDF's
     * Normal input inside a mix, Principled's Coat Normal (Cycles gives
     * the coat the interpolated normal when the input is unlinked, not
     * the base's normal map). -1: the shading normal. Needs a shader. */
    int node_normal_input;
} sunlit_material_params;

/* Defaults: LAMBERT, color 0.8 grey, tint 1 (clear), roughness 0.2, ior 1.5, the complex
 * index of aluminium (SUNLIT_METAL_ALUMINIUM), complex Fresnel, no
 * children, mix_weight 0.5, no table, no emission, every *_input -1, no
 * shader, anisotropy_aspect 1, anisotropic_rotation 0. */
SUNLIT_API void sunlit_material_params_init(sunlit_material_params *params);

/* Complex indices of refraction (R, G, B) for conductor presets; n then k.
 * Sources: Rakic 1995 (aluminium) and Johnson & Christy 1972 (gold, silver,
 * copper) at about 650, 550, 450 nm as tabulated by refractiveindex.info;
 * chromium from Palik's handbook (1985) spectral data reduced to RGB (as in
 * the Tungsten renderer's table); all rounded to 2 decimals. */
typedef enum sunlit_metal {
    SUNLIT_METAL_ALUMINIUM = 0,
    SUNLIT_METAL_CHROMIUM = 1,
    SUNLIT_METAL_GOLD = 2,
    SUNLIT_METAL_SILVER = 3,
    SUNLIT_METAL_COPPER = 4
} sunlit_metal;
/* Fill n[3], k[3] for a preset; SUNLIT_ERROR_INVALID_ARGUMENT for an
 * unknown one or NULL. Thread-safe. */
SUNLIT_API sunlit_status sunlit_metal_ior(sunlit_metal metal, double n[3], double k[3]);

/* A new material (caller destroys). Validates every field it uses, with a
 * message naming it; children are deep-copied (at most 8 levels). */
SUNLIT_API sunlit_status sunlit_material_create(const sunlit_material_params *params,
                                                sunlit_material **out);
SUNLIT_API void sunlit_material_destroy(sunlit_material *material);
/* Reference counting (a scene retains its materials; a TABLE material
 * retains its table, so the table's handle may be destroyed after create).
 * _destroy releases the creator's reference. Thread-safe. */
SUNLIT_API void sunlit_material_retain(sunlit_material *material);
SUNLIT_API void sunlit_material_release(sunlit_material *material);

/* Flags of a sample. */
typedef enum sunlit_material_flags {
    SUNLIT_MATERIAL_REFLECTION = 1,
    SUNLIT_MATERIAL_TRANSMISSION = 2,
    SUNLIT_MATERIAL_DELTA = 4 /* a mirror or smooth-glass lobe: pdf_w is a probability */
} sunlit_material_flags;

typedef struct sunlit_material_sample {
    size_t size;       /* set by sunlit_material_sample_init */
    double wi[3];      /* unit, towards the light */
    double weight[3];  /* f |cos theta_i| / pdf_w: multiply the throughput by it */
    /* Per steradian; for a delta lobe its discrete probability. 0 with
     * flags 0 when no direction was produced (absorbed, or a microfacet
     * sample below the horizon). */
    double pdf_w;
    unsigned flags;    /* sunlit_material_flags */
} sunlit_material_sample;

SUNLIT_API void sunlit_material_sample_init(sunlit_material_sample *sample);

/* f_s(wi -> wo) |cos theta_i| (RGB, 1/sr), delta components excluded.
 * Fails on NULL, non-finite or non-unit (|1 - |w|| > 1e-3) directions.
 * Thread-safe. */
SUNLIT_API sunlit_status sunlit_material_evaluate(const sunlit_material *material,
                                                  const double wo[3], const double wi[3],
                                                  double value_rgb[3]);
/* The density (per steradian) with which sunlit_material_sample draws wi
 * for wo, delta lobes excluded. Thread-safe. */
SUNLIT_API sunlit_status sunlit_material_pdf(const sunlit_material *material,
                                             const double wo[3], const double wi[3],
                                             double *pdf_w);
/* Draw wi for wo from (u1, u2, u3) in [0, 1) (u3 chooses the lobe).
 * out->size must be set (sunlit_material_sample_init). Thread-safe. */
SUNLIT_API sunlit_status sunlit_material_sample_direction(const sunlit_material *material,
                                                          const double wo[3], double u1,
                                                          double u2, double u3,
                                                          sunlit_material_sample *out);
/* Emitted radiance towards wo (RGB, the units of emission_rgb). */
SUNLIT_API sunlit_status sunlit_material_emission(const sunlit_material *material,
                                                  const double wo[3], double rgb[3]);

/* The nodes per axis sunlit_brdf_bake uses for a model when given 0, 0, 0:
 * chosen per model so that the baked albedo stays within 1% of the
 * analytic model at sigma = 0..80 degrees with the default parameters
 * (docs/brdf.md, "Resolution study"). Thread-safe. */
SUNLIT_API sunlit_status sunlit_brdf_bake_default_nodes(sunlit_brdf_model model, int *n_sigma,
                                                        int *n_theta, int *n_phi);

/* ---- sun position, civil time and places (module solar) ------------------ */

/* A civil instant: the local date and clock time and the offset of that
 * clock from UTC (local = UTC + utc_offset_hours; Denver in winter is -7).
 * Years are astronomical (year 0 is 1 BC). Dates from 1582-10-15 are
 * Gregorian and earlier ones Julian, as in SPA (Reda & Andreas 2004, eq. 4);
 * 1582-10-05 to 1582-10-14 do not exist. Valid fields: year -2000..6000 (the
 * range SPA supports), month 1..12, day 1..length of the month (leap years
 * included), hour 0..24 (24 only as 24:00:00), minute 0..59, second in
 * [0, 60] (60 is a leap second, counted as the next minute's start),
 * |utc_offset_hours| <= 18. */
typedef struct sunlit_datetime {
    size_t size; /* sizeof(sunlit_datetime), set by its _init */
    int year, month, day;
    int hour, minute;
    double second;
    double utc_offset_hours;
} sunlit_datetime;

/* Set size and the instant 2000-01-01T12:00:00Z (J2000.0), a valid one;
 * call it before filling or receiving a datetime. */
SUNLIT_API void sunlit_datetime_init(sunlit_datetime *value);

/* SUNLIT_OK if every field is in range, else SUNLIT_ERROR_INVALID_ARGUMENT
 * with a message naming the field. Thread-safe. */
SUNLIT_API sunlit_status sunlit_datetime_validate(const sunlit_datetime *time);

/* The Julian day (UT, days since -4712-01-01 12:00 UT) of a civil instant:
 * SPA eq. 4. *jd is untouched on failure. Thread-safe. */
SUNLIT_API sunlit_status sunlit_datetime_to_julian_day(const sunlit_datetime *time,
                                                       double *jd);

/* The inverse: the civil instant of Julian day jd (UT) on a clock at
 * utc_offset_hours (Meeus, Astronomical Algorithms, 2nd ed., ch. 7). The
 * second is in [0, 60), rounded to 0.1 ms (a double JD resolves ~40 us).
 * jd must give a year in -2000..6000. Thread-safe. */
SUNLIT_API sunlit_status sunlit_datetime_from_julian_day(double jd, double utc_offset_hours,
                                                         sunlit_datetime *out);

/* Parse an ISO 8601 extended date-time with an explicit offset:
 * "2003-10-17T12:30:30-07:00", "2003-10-17T19:30:30Z", "...+05:30",
 * "...+0530", "...+05", seconds optional ("2003-10-17T12:30Z"), with an
 * optional fraction ("12:30:30.25"; '.' or ','). 't' or a space may replace
 * 'T', 'z' may replace 'Z'. A string without an offset is refused, since the
 * instant would be ambiguous. On failure SUNLIT_ERROR_INVALID_ARGUMENT with
 * a message giving the character offset and what was expected; *out is
 * untouched. Thread-safe. */
SUNLIT_API sunlit_status sunlit_datetime_parse(const char *text, sunlit_datetime *out);

/* Write `time` as ISO 8601 ("2003-10-17T12:30:30-07:00"), the second with
 * `second_decimals` (0..6) decimals, rounded with the carry into minutes,
 * hours and days. capacity of 40 bytes always suffices; a smaller buffer
 * that cannot hold the text gives SUNLIT_ERROR_INVALID_ARGUMENT. */
SUNLIT_API sunlit_status sunlit_datetime_format(const sunlit_datetime *time,
                                                int second_decimals, char *buffer,
                                                size_t capacity);

/* Where and under which air the sun is seen (NREL SPA inputs). */
typedef struct sunlit_solar_params {
    size_t size; /* sizeof(sunlit_solar_params), set by its _init */
    double latitude_deg;   /* geodetic, north positive, [-90, 90] */
    double longitude_deg;  /* east positive, [-180, 180] */
    double elevation_m;    /* above sea level, >= -6500000 (SPA's bound) */
    double pressure_mbar;  /* annual mean local pressure, (0, 5000], for refraction */
    double temperature_c;  /* annual mean local temperature, (-273, 6000] */
    /* TT - UT in seconds (SPA's Delta T), |delta_t_s| <= 8000. 69 s fits
     * 2020-2026 (IERS; 63.8 s in 2000, 29 s in 1950, -2.7 s in 1900). Only
     * the ephemeris is evaluated at TT, so an error of 1 s here moves the
     * sun by ~0.00001 deg; an error of 1 s in the clock (UT) by up to
     * 0.004 deg. */
    double delta_t_s;
    /* UT1 - UTC in seconds, (-1, 1) (IERS Bulletin A; 0 when unknown). */
    double delta_ut1_s;
    /* Refraction at the horizon, degrees, |value| <= 5: with the sun's
     * radius it sets the elevation below which no refraction is applied and
     * the rise/set altitude (SPA eq. 42 and A.2). */
    double atmos_refraction_deg;
} sunlit_solar_params;

/* Defaults: latitude, longitude, elevation 0; 1013.25 mbar; 15 C; Delta T
 * 69 s; Delta UT1 0; refraction 0.5667 deg (SPA's values). */
SUNLIT_API void sunlit_solar_params_init(sunlit_solar_params *params);

/* The sun seen by the observer (SPA section 3). Angles in degrees. */
typedef struct sunlit_sun_position {
    size_t size; /* sizeof(sunlit_sun_position), set by its _init */
    /* Topocentric zenith angle with atmospheric refraction, [0, 180]
     * (SPA eq. 44). */
    double zenith_deg;
    /* Topocentric azimuth from north towards east, [0, 360) (SPA eq. 46),
     * the convention of an unrotated panorama (+Y north, +X east). With the
     * sun exactly at the zenith or the observer exactly at a pole the
     * direction is degenerate; the value is then still defined (atan2 of the
     * terms, 180 when both vanish), never NaN. */
    double azimuth_deg;
    double elevation_deg;            /* 90 - zenith_deg, refraction included */
    double elevation_unrefracted_deg; /* e0, topocentric, no refraction (eq. 41) */
    double refraction_deg;           /* Delta e (eq. 42), 0 below the horizon */
    /* Topocentric right ascension [0, 360), declination and local hour angle
     * (-180, 180], west of the meridian positive (eq. 38-40). */
    double right_ascension_deg;
    double declination_deg;
    double hour_angle_deg;
    /* Geocentric values (eq. 30-31), for checks against almanacs. */
    double geocentric_right_ascension_deg;
    double geocentric_declination_deg;
    /* Apparent solar time minus mean solar time, minutes, [-20, 20]
     * (SPA appendix A.1). */
    double equation_of_time_min;
    double earth_sun_distance_au;    /* R (eq. 10) */
    double julian_day;               /* UT, of the instant computed */
} sunlit_sun_position;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_sun_position_init(sunlit_sun_position *value);

/* The sun's position at a civil instant for the observer in params (NULL:
 * the defaults, i.e. 0 N 0 E at sea level). NREL SPA (Reda & Andreas 2004,
 * NREL/TP-560-34302, rev. 2008), uncertainty +-0.0003 deg for years -2000 to
 * 6000. Invalid fields give SUNLIT_ERROR_INVALID_ARGUMENT naming the field;
 * *out is untouched. Pure, thread-safe; about 9 microseconds a call. */
SUNLIT_API sunlit_status sunlit_sun_position_compute(const sunlit_solar_params *params,
                                                     const sunlit_datetime *time,
                                                     sunlit_sun_position *out);

/* The same at Julian day jd (UT): for sweeps and fits over time. jd must lie
 * in years -2000..6000. */
SUNLIT_API sunlit_status sunlit_sun_position_at_julian_day(const sunlit_solar_params *params,
                                                           double jd,
                                                           sunlit_sun_position *out);

/* Angle of incidence (degrees, [0, 180]) of the sun's rays on a plane tilted
 * slope_deg from the horizontal whose downhill direction faces
 * surface_azimuth_deg (from north towards east): SPA eq. 47 with its
 * azimuth rotation gamma = surface_azimuth_deg - 180. Pure, thread-safe. */
SUNLIT_API double sunlit_sun_incidence_deg(const sunlit_sun_position *position,
                                           double slope_deg, double surface_azimuth_deg);

typedef enum sunlit_sun_day_kind {
    SUNLIT_SUN_DAY_NORMAL = 0,      /* the sun rises and sets */
    SUNLIT_SUN_DAY_POLAR_DAY = 1,   /* it stays above the rise/set altitude */
    SUNLIT_SUN_DAY_POLAR_NIGHT = 2  /* it stays below it */
} sunlit_sun_day_kind;

/* Sunrise, transit and sunset of one local date (SPA appendix A.2). Times
 * are fractional hours of the local clock (the date's utc_offset_hours) in
 * [0, 24), each the event that falls within that local date (SPA itself
 * keeps events within the UT date, which differs for clocks far from UT;
 * the two agree for the report's example). Rise
 * and set are for the sun's upper limb at the altitude -(0.26667 +
 * atmos_refraction_deg), uncertainty about +-30 s (SPA A.2). */
typedef struct sunlit_sun_day {
    size_t size; /* sizeof(sunlit_sun_day), set by its _init */
    sunlit_sun_day_kind kind;
    double sunrise_hours;          /* -1 unless kind is SUNLIT_SUN_DAY_NORMAL */
    double transit_hours;          /* always defined: the sun's upper culmination */
    double sunset_hours;           /* -1 unless kind is SUNLIT_SUN_DAY_NORMAL */
    double transit_elevation_deg;  /* at transit, geocentric, no refraction (SPA A.2) */
    double equation_of_time_min;   /* at 0 h UT of the date */
} sunlit_sun_day;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_sun_day_init(sunlit_sun_day *value);

/* Compute the day's events for the date (year, month, day, utc_offset_hours
 * of `date`; its clock fields are checked but otherwise ignored). params
 * NULL: the defaults. Pure, thread-safe. */
SUNLIT_API sunlit_status sunlit_sun_day_compute(const sunlit_solar_params *params,
                                                const sunlit_datetime *date,
                                                sunlit_sun_day *out);

/* "normal", "polar_day", "polar_night"; static storage. */
SUNLIT_API const char *sunlit_sun_day_kind_name(sunlit_sun_day_kind kind);

/* A named place of the built-in table (city centres; see docs/solar.md). */
typedef struct sunlit_location {
    size_t size; /* sizeof(sunlit_location), set by its _init */
    const char *name;       /* "Washington, D.C."; static storage */
    const char *country;    /* "United States"; static storage */
    double latitude_deg;    /* north positive */
    double longitude_deg;   /* east positive */
    double elevation_m;     /* above sea level */
    double utc_offset_hours; /* standard time (no daylight saving) */
    /* Fields appended after the first release. */
    /* IANA tz database zone name ("Europe/Berlin"), static storage: with
     * sunlit_time_zone_localize it gives the place's clock with its
     * daylight saving rules. */
    const char *time_zone;
} sunlit_location;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_location_init(sunlit_location *value);

/* Number of places in the table. Thread-safe. */
SUNLIT_API int sunlit_location_count(void);

/* Copy place `index` (0 .. count-1) to *out. Thread-safe. */
SUNLIT_API sunlit_status sunlit_location_get(int index, sunlit_location *out);

/* Find a place by name, ignoring case, spaces and punctuation
 * ("washington dc" finds "Washington, D.C."). SUNLIT_ERROR_INVALID_ARGUMENT
 * naming the string when nothing matches. Thread-safe. */
SUNLIT_API sunlit_status sunlit_location_find(const char *name, sunlit_location *out);

/* ---- time zones (module tz) ----
 *
 * Local clock time in an IANA time zone, read from the system's tz
 * database: the TZif files (RFC 8536; versions 1 to 4, 64-bit data and the
 * POSIX TZ rule of the footer for instants after the last transition) in
 * /usr/share/zoneinfo (Debian's tzdata), or in the directory named by the
 * environment variable TZDIR when it is set. The process-wide TZ variable
 * is neither read nor changed, so these calls are thread-safe; each call
 * reads the zone's file (a few kB, about 6 microseconds) and keeps nothing.
 * TZDIR is read with getenv(): do not change it while other threads call. */

#define SUNLIT_TIME_ZONE_ABBREVIATION_SIZE 16

/* How a local clock time maps to instants. Values are pinned. */
typedef enum sunlit_local_time_kind {
    SUNLIT_LOCAL_TIME_UNIQUE = 0,   /* one instant */
    /* The clock went back over it (autumn): two instants; the first, the
     * offset before the transition, is taken (Python's zoneinfo, fold=0). */
    SUNLIT_LOCAL_TIME_REPEATED = 1,
    /* The clock jumped over it (spring): no instant; it is read with the
     * offset before the gap (Python's zoneinfo, fold=0). */
    SUNLIT_LOCAL_TIME_SKIPPED = 2
} sunlit_local_time_kind;

typedef struct sunlit_time_zone_offset {
    size_t size; /* sizeof(sunlit_time_zone_offset), set by its _init */
    double utc_offset_hours;        /* local = UTC + offset; Berlin in June +2 */
    int is_dst;                     /* 1 during daylight saving time */
    char abbreviation[SUNLIT_TIME_ZONE_ABBREVIATION_SIZE]; /* "CEST", "+0530" */
    sunlit_local_time_kind kind;    /* UNIQUE for sunlit_time_zone_offset_at */
} sunlit_time_zone_offset;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_time_zone_offset_init(sunlit_time_zone_offset *value);

/* The offset of zone `zone` ("Europe/Berlin") at the instant unix_seconds
 * (seconds since 1970-01-01T00:00Z, leap seconds not counted).
 * SUNLIT_ERROR_INVALID_ARGUMENT for a name that is not a zone (or has no
 * file), SUNLIT_ERROR_IO for a damaged file. Thread-safe. */
SUNLIT_API sunlit_status sunlit_time_zone_offset_at(const char *zone, double unix_seconds,
                                                    sunlit_time_zone_offset *out);

/* Read the date and clock fields of *time as local time in `zone` and set
 * time->utc_offset_hours to the offset in effect there (its input value is
 * ignored); *out (may be NULL) receives the offset, abbreviation and kind.
 * Dates are read as proleptic Gregorian. Thread-safe. */
SUNLIT_API sunlit_status sunlit_time_zone_localize(const char *zone, sunlit_datetime *time,
                                                   sunlit_time_zone_offset *out);

/* ---- what kind of panorama it is (module classify) ---- */

/* The paper's corrections (section 4) assume an outdoor daylight panorama
 * whose brightest source is the sun. Studios, interiors, night scenes and
 * sunsets break that premise: their brightest source is a lamp, or a sun
 * whose weakness is real. The classification tells them apart from the
 * measurements below (docs/correction.md, "What kind of panorama"), and the
 * corrections follow it. Values are pinned. */
typedef enum sunlit_scene_kind {
    SUNLIT_SCENE_DAYLIGHT_SUN = 0,    /* a sun in an open daylight sky */
    SUNLIT_SCENE_DAYLIGHT_NO_SUN = 1, /* overcast, or the sun hidden or out of the map */
    SUNLIT_SCENE_TWILIGHT = 2,        /* the sun's centre below 5 deg, the sky still bright */
    SUNLIT_SCENE_NIGHT = 3,           /* a dark sky, lamps */
    SUNLIT_SCENE_INTERIOR = 4,        /* a room: sky, if any, only through windows */
    SUNLIT_SCENE_STUDIO = 5           /* lamps and softboxes over a dark surround */
} sunlit_scene_kind;
#define SUNLIT_SCENE_KIND_COUNT 6

/* "daylight_sun", "daylight_no_sun", "twilight", "night", "interior",
 * "studio"; NULL for an unknown value. Static storage, thread-safe. */
SUNLIT_API const char *sunlit_scene_kind_name(sunlit_scene_kind kind);

/* The evidence a classification rests on (sunlit_scene_class.evidence):
 * each flag is one measured fact that passed its threshold; the fields of
 * sunlit_scene_class hold the figures. Values are pinned. */
typedef enum sunlit_scene_evidence {
    /* The sun candidate is a solar disc: unclipped with a core (full width
     * at half maximum) no wider than 1.5 deg in radius, or clipped, and at
     * least 30 times the median of the sky 5-10 deg around it. */
    SUNLIT_EVIDENCE_SOLAR_DISC = 1 << 0,
    /* No source, or none that is a solar disc (an aureole, a bright cloud,
     * a lamp wider than the sun's blur). */
    SUNLIT_EVIDENCE_NO_SOLAR_DISC = 1 << 1,
    /* At least 25% of the sky from 5 to 88 deg is open sky (smooth,
     * sky-coloured, within a factor of 2 of the best fitting CIE sky). */
    SUNLIT_EVIDENCE_OPEN_SKY = 1 << 2,
    /* Less than 25% is (a ceiling, a studio's black, dense foliage). */
    SUNLIT_EVIDENCE_LITTLE_OPEN_SKY = 1 << 3,
    /* Several sources of comparable power: the second carries at least a
     * tenth of the first's normal illuminance. The sun outshines every
     * other source of a daylight map a hundredfold. */
    SUNLIT_EVIDENCE_COMPARABLE_SOURCES = 1 << 4,
    /* The upper hemisphere outside the sources is darker than the lower
     * (a studio's black above a lit floor) while the sources carry most of
     * the light from above. */
    SUNLIT_EVIDENCE_DARK_SURROUND = 1 << 5,
    /* The solar disc's centre is below 5 deg of elevation. */
    SUNLIT_EVIDENCE_LOW_SUN = 1 << 6,
    /* A calibrated map whose sky (the median of the upper hemisphere
     * outside the sources) is below 1 cd/m^2: night. */
    SUNLIT_EVIDENCE_DARK_SKY = 1 << 7,
    /* A calibrated map whose sky is above 200 cd/m^2: daylight (a sunset
     * sky is a few thousand, an overcast day's ten thousand). */
    SUNLIT_EVIDENCE_DAYLIGHT_LEVEL = 1 << 8,
    /* Every source lies within 15 deg of the horizon (street lamps, the
     * lights of a town) and the sky holds no solar disc. */
    SUNLIT_EVIDENCE_LAMPS_AT_HORIZON = 1 << 9,
    /* The sky's mean colour is daylight: within 0.02 of the CIE daylight
     * locus in CIE 1960 (u, v), 4000-25000 K (CIE 15:2004). */
    SUNLIT_EVIDENCE_DAYLIGHT_SKY_COLOUR = 1 << 10,
    /* It is not (a room's warm walls, a sodium-lit night sky). */
    SUNLIT_EVIDENCE_SKY_COLOUR_NOT_DAYLIGHT = 1 << 11,
    /* The sun candidate's colour is that of the direct sun at its
     * elevation (a Planckian colour whose reciprocal temperature is within
     * 120 mired of the clear-sky model's), so air mass may have reddened
     * it as measured. */
    SUNLIT_EVIDENCE_SUN_COLOUR_FITS_ELEVATION = 1 << 12,
    /* The brightest source's colour is a lamp's and not the sun's at its
     * elevation: warm (2700-5000 K) high in the sky, or off the Planckian
     * locus by more than 0.012 (LEDs, discharge lamps). */
    SUNLIT_EVIDENCE_LAMP_COLOUR = 1 << 13,
    /* The best fitting CIE sky is an overcast type (1-5). */
    SUNLIT_EVIDENCE_OVERCAST_SKY = 1 << 14,
    /* The best fitting CIE sky is a clear or partly cloudy type (6-15). */
    SUNLIT_EVIDENCE_SUNNY_SKY = 1 << 15,
    /* The sources give more than 3 times the horizontal illuminance, over
     * the sky's, that the IES clear sky's sun gives at the candidate's
     * elevation: no sun outshines its sky that much (the clearest sky has
     * the highest ratio), lamps over a dark surround do. */
    SUNLIT_EVIDENCE_SOURCES_OUTSHINE_SKY = 1 << 16,
    /* The light from above comes from a few bright patches over a dark
     * surround that detection did not take as sources (softboxes wider than
     * its R): the brightest 5% of the upper hemisphere's solid angle carries
     * more than 65% of its light and the hemisphere's median is under a
     * tenth of its mean. A sky's brightest 5% carry 7-35%. */
    SUNLIT_EVIDENCE_CONCENTRATED_LIGHT = 1 << 17
} sunlit_scene_evidence;

/* "solar_disc", "no_solar_disc", "open_sky", "little_open_sky",
 * "comparable_sources", "dark_surround", "low_sun", "dark_sky",
 * "daylight_level", "lamps_at_horizon", "daylight_sky_colour",
 * "sky_colour_not_daylight", "sun_colour_fits_elevation", "lamp_colour",
 * "overcast_sky", "sunny_sky", "sources_outshine_sky", "concentrated_light";
 * NULL for anything but one flag. Static
 * storage, thread-safe. */
SUNLIT_API const char *sunlit_scene_evidence_name(sunlit_scene_evidence evidence);
/* One sentence saying what the flag measured. NULL as above. */
SUNLIT_API const char *sunlit_scene_evidence_text(sunlit_scene_evidence evidence);

typedef struct sunlit_scene_class {
    size_t size; /* sizeof(sunlit_scene_class), set by its _init */
    sunlit_scene_kind kind;
    /* 0.5..1: how clearly the deciding measurements passed their
     * thresholds (1 far past every one, 0.5 on a threshold). */
    double confidence;
    unsigned evidence; /* sunlit_scene_evidence flags that were measured true */
    /* The sun candidate: the source detection marked is_sun, else the
     * brightest above the horizon; -1 when there is none. The figures
     * below are 0 without one. */
    int sun_index;
    double sun_elevation_deg;    /* panorama frame */
    /* Radius of the disc with the solid angle of the candidate's pixels at
     * least half its peak excess over the fill (its full width at half
     * maximum), degrees: the sun's 0.27 deg blurred by the lens to about a
     * degree; a ceiling lamp or a softbox is wider. */
    double sun_core_radius_deg;
    /* Its peak luminance over the median of the map 5-10 deg from its
     * centre (outside every source): 1e3-1e5 for a real sun, a few for an
     * aureole or a bright cloud. */
    double sun_contrast;
    int sun_clipped;
    /* Its correlated colour temperature (K, on the Planckian locus from
     * 1000 to 20000 K, CIE 15:2004 9.5) and signed distance Duv from it,
     * and the temperature of the direct sun at its elevation through a
     * clear atmosphere (a 5772 K black body attenuated by Rayleigh and
     * aerosol extinction over the Kasten-Young air mass; 0 below the
     * horizon). */
    double sun_cct_k, sun_duv, sun_expected_cct_k;
    /* The second brightest source's normal illuminance over the first's,
     * 0..1 (0 with fewer than two sources). */
    double second_source_share;
    /* Every source within 15 deg of the horizon (0 without sources). */
    int sources_near_horizon;
    /* Open-sky share of the sky from 5 to 88 deg (see
     * sunlit_compensation.open_sky_fraction), -1 when no CIE sky could be
     * fitted; the best fitting CIE type (0 when none) and its RMS log
     * error over the open sky. */
    double open_sky_fraction;
    int sky_cie_type;
    double sky_cie_rms_log_error;
    /* The luminance-weighted mean colour of the upper hemisphere outside
     * the sources: its correlated colour temperature (K) and its distance
     * from the CIE daylight locus (CIE 15:2004 eq. 3.3-3.4, 4000-25000 K)
     * in CIE 1960 (u, v). */
    double sky_cct_k, sky_daylight_distance;
    /* Mean luminance of the upper hemisphere (above 5 deg) over that of
     * the lower (below -5 deg), sources excluded. */
    double upper_lower_ratio;
    /* Median luminance of the upper hemisphere outside the sources (over
     * solid angle), cd/m^2 with the map's nits_per_unit; meaningful when
     * calibrated is 1 (the scale came from the file or the caller). */
    double sky_luminance_nits;
    int calibrated;
    /* The sources' share of the horizontal illuminance from above,
     * sources / (sources + residual sky), 0..1. */
    double sources_share;
    /* The share of the upper hemisphere's light (luminance times solid
     * angle above 5 deg, outside the sources) that its brightest 5% of
     * solid angle carries, 0..1, and the hemisphere's median luminance over
     * its mean (about 0.4-1.2 for a sky, under 0.1 for a dark surround). */
    double light_concentration;
    double median_over_mean;
} sunlit_scene_class;

/* Zero every field but sun_index and open_sky_fraction (-1: none), and set
 * size (results: call before passing it). */
SUNLIT_API void sunlit_scene_class_init(sunlit_scene_class *value);

/* Classify `map` from its extraction (sunlit_detect on the same map).
 * Fails with SUNLIT_ERROR_INVALID_ARGUMENT for NULL arguments, a map that
 * is not the one detected or has no valid pixel. About as costly as one
 * CIE type fit (sunlit_correct_fit_sky_type). Thread-safe; reads its
 * inputs only. */
SUNLIT_API sunlit_status sunlit_classify_scene(const sunlit_image *map,
                                               const sunlit_extraction *extraction,
                                               sunlit_scene_class *out);

/* ---- sun correction (module correct; paper section 4) ---- */

/* The paper's two corrections of a sun the photograph underestimated, and
 * the fits they need. docs/correction.md explains when to use which.
 *
 * "Sun flux" in this API is the sun's illuminance at normal incidence E_n
 * (lux): the flux density a parallel light carries, what a renderer's sun
 * lamp takes. Every result also gives the horizontal illuminance
 * E_h = E_n sin(h). The paper's "8916 lx measured, 70060 lx reconstructed"
 * is read as E_n (70060 lx is the IES clear-sky E_dn of a sun about 20 deg
 * high; as E_h it would need a sun about 47 deg high).
 *
 * HDRI azimuth: the rotation (degrees, right-handed about +Z) of the
 * panorama as Blender's world Mapping node (type Point, rotation Z) applies
 * it: a pixel seen along image direction d appears in the world along
 * Rz(-azimuth) d, so a source at image azimuth A (from north towards east)
 * appears at world azimuth A + azimuth. sunlit_sky_render's
 * hdri_rotation_deg is the same quantity. */

/* Warning flags of a correction (sunlit_compensation.warnings and
 * sunlit_reconstruction.warnings). A warning is not a failure: the result
 * is still given, and the flag says why it should not be trusted as is.
 * Values are pinned; sunlit_correction_warning_name/_text describe each. */
typedef enum sunlit_correction_warning {
    /* The measured sun's E_n exceeds the extraterrestrial illuminance of
     * its date (IES E_xn = 127.5 klx x eccentricity, at most ~132 klx at
     * perihelion): impossible, so the map's absolute scale is wrong: its
     * nits_per_unit, or in a reconstruction a sky pixel that is not open
     * sky. */
    SUNLIT_CORRECT_WARN_SUN_ABOVE_EXTRATERRESTRIAL = 1 << 0,
    /* The sun is flagged clipped: its energy is a lower bound. */
    SUNLIT_CORRECT_WARN_CLIPPED_SUN = 1 << 1,
    /* The correction would have scaled a clipped sun down; it was kept
     * (scale 1), since a clipped sun's true energy is more, not less. */
    SUNLIT_CORRECT_WARN_CLIPPED_NOT_SCALED_DOWN = 1 << 2,
    /* The CIE type used fits the open sky poorly: RMS log error above 0.5
     * (a factor of 1.65), so the model's level at the sky pixel is
     * uncertain by as much. */
    SUNLIT_CORRECT_WARN_POOR_SKY_FIT = 1 << 3,
    /* The sky pixel is not open sky (textured, not sky-coloured or more
     * than a factor of 1.5 from the fitted sky); with the automatic pixel:
     * no candidate qualified and the best one was used. */
    SUNLIT_CORRECT_WARN_SKY_PIXEL_NOT_OPEN = 1 << 4,
    /* Less than half of the sky (5-88 deg elevation) is open: walls or
     * trees hide the rest, so the sky's measured illuminance is too low
     * and a sun:sky target is met without the sun being right. */
    SUNLIT_CORRECT_WARN_SKY_OBSTRUCTED = 1 << 5,
    /* The sun after compensation exceeds the extraterrestrial illuminance
     * (calibrated maps only): the target ratio cannot hold on this map. */
    SUNLIT_CORRECT_WARN_CORRECTED_ABOVE_EXTRATERRESTRIAL = 1 << 6,
    /* The map's nits_per_unit was assumed (1), so compensation's lux are
     * relative and cannot be checked against the solar constant. */
    SUNLIT_CORRECT_WARN_UNCALIBRATED = 1 << 7,
    /* The panorama is not daylight with a sun (sunlit_classify_scene: a
     * studio, an interior, a night, an overcast day, a twilight without a
     * disc): the sources were left as measured (scale 1) unless the caller
     * forced the correction, in which case it applied and this stays set. */
    SUNLIT_CORRECT_WARN_NOT_DAYLIGHT = 1 << 8,
    /* The best fitting CIE sky is an overcast type (1-5), under which the
     * sun is legitimately weak: the fitted-sky target has no direct sun,
     * so the sources were left as measured. */
    SUNLIT_CORRECT_WARN_NO_SUN_TARGET = 1 << 9,
    /* The target ratio (fixed or IES clear) is more than 3 times away from
     * the fitted sky's own ratio at the sun's elevation (IES, for the sky
     * condition of the fitted CIE type). */
    SUNLIT_CORRECT_WARN_RATIO_FAR_FROM_SKY = 1 << 10,
    /* Reconstruction: at the given time and rotation the model sun is more
     * than 5 deg from the detected one (sunlit_sun_fit.residual_before_deg):
     * the place, date, time or HDRI azimuth is wrong, or the fit moved
     * them (time_shift_minutes, hdri_azimuth_deg say how far). */
    SUNLIT_CORRECT_WARN_SUN_POSITION_MISMATCH = 1 << 11
} sunlit_correction_warning;

/* "sun_above_extraterrestrial", "clipped_sun", "clipped_not_scaled_down",
 * "poor_sky_fit", "sky_pixel_not_open", "sky_obstructed",
 * "corrected_above_extraterrestrial", "uncalibrated", "not_daylight",
 * "no_sun_target", "ratio_far_from_sky", "sun_position_mismatch"; NULL for
 * anything but one flag. Static storage, thread-safe. */
SUNLIT_API const char *sunlit_correction_warning_name(sunlit_correction_warning warning);
/* One sentence: what the flag means and its likely cause. NULL as above. */
SUNLIT_API const char *sunlit_correction_warning_text(sunlit_correction_warning warning);

/* The RMS log error above which SUNLIT_CORRECT_WARN_POOR_SKY_FIT is set,
 * and the open-sky fraction below which SUNLIT_CORRECT_WARN_SKY_OBSTRUCTED
 * is. */
#define SUNLIT_CORRECT_POOR_FIT_RMS_LOG 0.5
#define SUNLIT_CORRECT_MIN_OPEN_SKY_FRACTION 0.5
/* A fixed target further than this factor from the fitted sky's own ratio
 * sets SUNLIT_CORRECT_WARN_RATIO_FAR_FROM_SKY; a model sun further than
 * this many degrees from the detected one sets
 * SUNLIT_CORRECT_WARN_SUN_POSITION_MISMATCH. */
#define SUNLIT_CORRECT_RATIO_FAR_FACTOR 3.0
#define SUNLIT_CORRECT_SUN_MISMATCH_DEG 5.0

/* Which sun:sky ratio compensation aims at. Values are pinned. */
typedef enum sunlit_ratio_mode {
    SUNLIT_RATIO_FIXED = 0, /* fixed_ratio: the paper's 4 */
    SUNLIT_RATIO_IES = 1,   /* IES E_dh / E_kh for the sun's elevation (sunlit_daylight) */
    /* The fitted sky's own ratio: the best fitting CIE type's IES condition
     * (types 11-15 clear, 6-10 partly cloudy) at the sun's elevation; an
     * overcast type (1-5) has no direct-sun target and leaves the sources
     * as measured (SUNLIT_CORRECT_WARN_NO_SUN_TARGET). A sky that cannot be
     * fitted takes the clear sky's. */
    SUNLIT_RATIO_FITTED_SKY = 2
} sunlit_ratio_mode;

typedef struct sunlit_compensation_params {
    size_t size; /* sizeof(sunlit_compensation_params), set by its _init */
    sunlit_ratio_mode ratio_mode;
    double fixed_ratio;             /* > 0, finite */
    /* The source taken as the sun (its elevation sets the IES ratio and its
     * flux is reported): -1 = the one detection marked is_sun, else the
     * brightest; 0.. = that source. Every source is scaled. */
    int sun_index;
    int day_of_year;                /* for the IES ratio; 0 = mean distance, else 1..366 */
    sunlit_sky_condition condition; /* for the IES ratio; not OVERCAST */
    /* Fields appended after the first release. */
    /* 1: scale the sources whatever the classification says (the
     * not_daylight warning is kept); 0: only a daylight_sun map, or a
     * twilight one with a solar disc above the horizon, is scaled. */
    int force;
} sunlit_compensation_params;

/* Defaults: SUNLIT_RATIO_FIXED, fixed_ratio 4, sun_index -1, day_of_year 0,
 * SUNLIT_SKY_CLEAR, force 0. */
SUNLIT_API void sunlit_compensation_params_init(sunlit_compensation_params *params);

/* What compensation found. Illuminances in lux with the map's current
 * nits_per_unit. */
typedef struct sunlit_compensation {
    size_t size; /* sizeof(sunlit_compensation), set by its _init */
    double sun_elevation_deg;          /* of the sun source, image frame */
    double fixed_ratio;                /* as given */
    double ies_ratio;                  /* IES E_dh / E_kh at that elevation (0 at h <= 0) */
    double target_ratio;               /* the one applied (fixed or IES) */
    double sky_illuminance_h_lx;       /* E_sky,h of the residual upper hemisphere */
    double sources_illuminance_h_lx;   /* all sources, before */
    double ratio_before;               /* sources / sky, before */
    /* s >= 1: every source is multiplied by it, the sky is untouched. */
    double scale;
    /* 1 when the map already met the target (ratio_before >= target): the
     * correction only ever scales up, so scale is then exactly 1. */
    int already_met;
    double sun_flux_measured_lx;       /* the sun's E_n before */
    double sun_flux_corrected_lx;      /* scale * measured */
    double sun_illuminance_h_measured_lx;
    double sun_illuminance_h_corrected_lx;
    double sources_illuminance_h_corrected_lx; /* = target_ratio * sky unless already met */
    /* Fields appended after the first release. */
    unsigned warnings;                 /* sunlit_correction_warning flags */
    /* Share of the sky's solid angle from 5 to 88 deg elevation (outside
     * the sources) that is open sky: smooth, sky-coloured and within a
     * factor of 2 of the best fitting CIE sky. -1 when the sky could not
     * be fitted (too few open pixels); SUNLIT_CORRECT_WARN_SKY_OBSTRUCTED
     * is then set too. */
    double open_sky_fraction;
    double extraterrestrial_lx;        /* IES E_xn for day_of_year, lux */
    int sun_clipped;                   /* the sun source's clipped flag */
    int sun_index;                     /* the source taken as the sun */
    /* The classification the correction followed (sunlit_classify_scene). */
    sunlit_scene_kind scene_kind;
    double scene_confidence;
    /* The best fitting CIE type (0 when the sky could not be fitted) and
     * its own sun:sky ratio at the sun's elevation (IES, the type's
     * condition; 0 for an overcast type or a sun at or below the horizon). */
    int sky_cie_type;
    double sky_ratio;
    /* The scale the target asked for (>= 1), applied or not: scale is 1
     * when the classification (or an overcast fitted sky) kept the sources
     * as measured. */
    double scale_asked;
} sunlit_compensation;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_compensation_init(sunlit_compensation *value);

/* The paper's first correction: scale the sources of `extraction` (from
 * sunlit_detect on `map`) so that their horizontal illuminance is
 * target_ratio times the residual sky's. params NULL: the defaults.
 * The map is classified first (sunlit_classify_scene, reported in
 * scene_kind): only a daylight_sun map, or a twilight one whose solar disc
 * is above the horizon, is scaled unless params->force; any other keeps
 * scale 1 (scale_asked says what the target asked) with
 * SUNLIT_CORRECT_WARN_NOT_DAYLIGHT. `warnings` also reports a clipped sun,
 * a sun above the extraterrestrial illuminance (before or after;
 * calibrated maps only), an assumed nits_per_unit, an obstructed sky (the
 * target is then unreliable: walls or trees cut the sky's light, so the
 * ratio is met too easily), an overcast fitted sky without a target, and
 * a target more than 3 times from the fitted sky's own ratio.
 * SUNLIT_ERROR_NO_SOLUTION when there is no source, no sky light, or (IES
 * mode, a correction that applies) the sun at or below the horizon where
 * IES has no ratio. Pure, thread-safe; one detection-sized pass over the
 * map and one CIE type fit. */
SUNLIT_API sunlit_status sunlit_correct_compensate(const sunlit_image *map,
                                                   const sunlit_extraction *extraction,
                                                   const sunlit_compensation_params *params,
                                                   sunlit_compensation *out);

/* The extraction's sources with irradiance_rgb, illuminance_normal_lx,
 * illuminance_h_lx and peak_luminance multiplied by scale (finite, >= 0),
 * for writing corrected lights. A source whose colour_plausible is 0 gets
 * irradiance_rgb = its luminance times daylight_rgb (its colour is not
 * trusted; its energy is). Size query first: with sources NULL,
 * *count receives the number of sources; otherwise up to capacity are
 * written and *count receives the number written. Thread-safe. */
SUNLIT_API sunlit_status sunlit_correct_scaled_sources(const sunlit_extraction *extraction,
                                                       double scale, sunlit_source *sources,
                                                       int capacity, int *count);

/* Fitting the model sun (NREL SPA) to a detected one. The place and air
 * (sunlit_solar_params) and the given clock time (sunlit_datetime) are
 * separate arguments of the fit, not fields: no public struct nests another
 * (docs/api.md). */
typedef struct sunlit_sun_fit_params {
    size_t size; /* sizeof(sunlit_sun_fit_params), set by its _init */
    double hdri_azimuth_deg;     /* the panorama's rotation (see above) */
    int fit_time;                /* 1: solve the time so the elevations match */
    int fit_azimuth;             /* 1: solve the rotation so the azimuths match */
    /* The time is searched within +- window_hours of the given time
     * (0 < w <= 24);
     * the answer may fall on the neighbouring date. */
    double window_hours;
    /* A detected sun up to this much above the highest model elevation of
     * the window is matched at the culmination (detection scatter at
     * noon); beyond it the fit fails. Degrees, >= 0. */
    double elevation_tolerance_deg;
} sunlit_sun_fit_params;

/* Defaults: azimuth 0, fit_time and fit_azimuth 0, window_hours 12,
 * elevation_tolerance_deg 0.5. */
SUNLIT_API void sunlit_sun_fit_params_init(sunlit_sun_fit_params *params);

typedef struct sunlit_sun_fit {
    size_t size; /* sizeof(sunlit_sun_fit), set by its _init */
    /* The fitted (or given) instant, UT. Its clock time on the given UTC
     * offset is sunlit_datetime_from_julian_day(julian_day, offset), and the
     * model sun's whole position sunlit_sun_position_at_julian_day(solar,
     * julian_day): the very calls the fit makes, so they agree exactly. */
    double julian_day;
    double time_shift_minutes;       /* fitted - given */
    int day_shift;                   /* local date of the answer - given date: -1, 0, 1 */
    double hdri_azimuth_deg;         /* fitted (or given), (-180, 180] */
    /* The model sun at julian_day, world frame (sunlit_sun_position's
     * elevation_deg, refraction included, and azimuth_deg). */
    double model_elevation_deg;
    double model_azimuth_deg;
    double detected_elevation_deg;
    double detected_azimuth_image_deg; /* in the panorama's own frame, [0, 360) */
    double detected_azimuth_world_deg; /* + hdri_azimuth_deg, [0, 360) */
    /* Angle between the model sun and the detected one seen in the world,
     * degrees, after the fit and before it (given time and azimuth). */
    double residual_deg;
    double residual_before_deg;
    /* 0 when the detected or the model sun is within 0.01 deg of the zenith:
     * the azimuth is then undefined and the given rotation is kept. */
    int azimuth_defined;
    int solutions;                   /* times in the window reaching the elevation */
    double window_max_elevation_deg; /* highest model elevation in the window */
    double window_min_elevation_deg; /* lowest */
} sunlit_sun_fit;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_sun_fit_init(sunlit_sun_fit *value);

/* Fit (or just compare) the model sun for params against the sun detected
 * along detected_direction (image frame, need not be unit, not zero). With
 * fit_time, the time nearest `time` within the window at which the
 * model's apparent (refracted) elevation equals the detected one; with
 * fit_azimuth, the rotation bringing the detected azimuth onto the model's.
 * SUNLIT_ERROR_NO_SOLUTION when the elevation is never reached in the
 * window, with a message giving the window's highest and lowest elevation
 * (polar night, a sun too high for the date and latitude).
 * solar: the place and air (NULL: sunlit_solar_params_init's defaults);
 * time: the given local clock time with its UTC offset (required); params:
 * NULL for the defaults. Every struct given must have its size set by its
 * _init. Pure, thread-safe; about 300 SPA evaluations. */
SUNLIT_API sunlit_status sunlit_correct_fit_sun(const sunlit_solar_params *solar,
                                                const sunlit_datetime *time,
                                                const sunlit_sun_fit_params *params,
                                                const double detected_direction[3],
                                                sunlit_sun_fit *out);

/* Fitting the CIE type to the open sky of a map. */
typedef struct sunlit_sky_type_fit {
    size_t size; /* sizeof(sunlit_sky_type_fit), set by its _init */
    int best_type;                                  /* 1..15 */
    /* RMS of ln(map / (k * L/L_z)) over the pixels each type keeps (index
     * type - 1). k is fitted per type to the sample's upper envelope, which
     * is the open sky (obstacles are darker than the sky they hide): from the
     * 75th percentile of ln(map / model), the pixels within ln 1.3 are
     * kept and k refitted as their least-squares value in ln, until the
     * kept set is stable. best_type minimises the truncated loss
     * sum min(r^2, ln(1.3)^2) over the WHOLE sample (MSAC, Torr and
     * Zisserman 2000), so a type keeping a sliver pays for what it drops. */
    double rms_log_error[SUNLIT_CIE_SKY_TYPE_COUNT];
    /* k: the fitted zenith luminance in map units, per type. */
    double zenith_map_value[SUNLIT_CIE_SKY_TYPE_COUNT];
    int64_t pixels_used; /* pixels best_type kept (the open sky) */
} sunlit_sky_type_fit;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_sky_type_fit_init(sunlit_sky_type_fit *value);

/* Fit the 15 CIE types to the open sky of the residual of `extraction` (on
 * `map`), the sun at sun_elevation_deg / sun_azimuth_deg in the PANORAMA's
 * frame. Open sky: finite pixels from 5 to 88 deg elevation, 5 deg or more
 * outside every source's disc, sky-coloured (no negative channel, blue at
 * least 0.55 of green: foliage, brick and soil are not), smooth (the
 * standard deviation of ln luminance over the ~1.8 deg window around the
 * pixel at most 0.08: facades and foliage are textured, a CIE sky is not),
 * and at least 5% of the 90th percentile of those (darker ones are taken
 * for ground and shade); at most ~20000 pixels, sampled evenly.
 * SUNLIT_ERROR_NO_SOLUTION with fewer than 50 such pixels. Thread-safe. */
SUNLIT_API sunlit_status sunlit_correct_fit_sky_type(const sunlit_image *map,
                                                     const sunlit_extraction *extraction,
                                                     double sun_elevation_deg,
                                                     double sun_azimuth_deg,
                                                     sunlit_sky_type_fit *out);

/* A suggested calibration pixel. */
typedef struct sunlit_sky_pixel {
    size_t size; /* sizeof(sunlit_sky_pixel), set by its _init */
    double u, v;               /* [0, 1], v = 0 the top edge */
    double elevation_deg;      /* above the horizon */
    double azimuth_deg;        /* panorama frame */
    double sun_distance_deg;   /* angle to the sun */
    /* |ln(map / model)| of the 1-degree neighbourhood, plus the spread of
     * ln(map / model) in it, plus 0.15 (1 - sin(elevation)): small where
     * the map agrees with the fitted type, is smooth and high. */
    double score;
} sunlit_sky_pixel;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_sky_pixel_init(sunlit_sky_pixel *value);

#define SUNLIT_SKY_PIXEL_MAX_SUGGESTIONS 16

/* Suggest open-sky pixels for calibration, best first: 10 deg or more above
 * the horizon, 30 deg or more from the sun, 20 deg or more apart, where the
 * residual agrees best with CIE type `cie_type` (1..15) scaled by
 * sunlit_correct_fit_sky_type's k. Only patches that qualify as open sky
 * are given: at least 90% of their pixels valid and sky-coloured, the
 * spread of ln(map / model) at most 0.08 (not textured), and within a
 * factor of 1.5 of the fitted model. Sun in the panorama's frame. Size
 * query first: with pixels NULL, *count receives how many would be given
 * (at most SUNLIT_SKY_PIXEL_MAX_SUGGESTIONS); otherwise up to capacity are
 * written. SUNLIT_ERROR_NO_SOLUTION when no pixel qualifies. Thread-safe. */
SUNLIT_API sunlit_status sunlit_correct_suggest_sky_pixels(const sunlit_image *map,
                                                           const sunlit_extraction *extraction,
                                                           int cie_type, double sun_elevation_deg,
                                                           double sun_azimuth_deg,
                                                           sunlit_sky_pixel *pixels,
                                                           int capacity, int *count);

/* The open-sky sample behind open_sky_fraction (sunlit_compensation), for
 * pictures and checks: the sampled pixels of the sky from 5 to 88 deg that
 * are sky-coloured and smooth (see sunlit_correct_fit_sky_type), each as
 * three doubles (u, v, open) with u, v the pixel centre in [0, 1] (v = 0
 * the top) and open 1 when the pixel lies within a factor of 2 of the best
 * fitting CIE type (open sky), 0 when it does not (a smooth wall, a cloud).
 * The sun at (sun_elevation_deg, sun_azimuth_deg) in the panorama's frame.
 * Size query first: with points NULL, *count receives the number of
 * sampled pixels; otherwise up to capacity are written (3 * capacity
 * doubles) and *count receives the number written. *best_type (may be
 * NULL) receives the fitted type. SUNLIT_ERROR_NO_SOLUTION when the sky
 * has too few open pixels to fit. Thread-safe. */
SUNLIT_API sunlit_status sunlit_correct_open_sky_points(const sunlit_image *map,
                                                        const sunlit_extraction *extraction,
                                                        double sun_elevation_deg,
                                                        double sun_azimuth_deg, double *points,
                                                        int64_t capacity, int64_t *count,
                                                        int *best_type);

typedef struct sunlit_reconstruction_params {
    size_t size; /* sizeof(sunlit_reconstruction_params), set by its _init */
    /* The open-sky pixel calibrating the model (u, v in [0, 1], v = 0 top);
     * a negative sky_u takes the best of sunlit_correct_suggest_sky_pixels,
     * or, when none qualifies, the best-scoring patch with
     * SUNLIT_CORRECT_WARN_SKY_PIXEL_NOT_OPEN. */
    double sky_u, sky_v;
    double sky_radius_deg;          /* neighbourhood averaged, (0, 10] */
    int cie_type;                   /* 1..15, or 0: the best fitting type */
    sunlit_sky_condition condition; /* the IES levels; not OVERCAST */
    int sun_index;                  /* the sun: -1 = is_sun, else the brightest */
    /* The sky pixel must be at least this far from the sun (its aureole
     * changes fast and holds the detection's fill) and this high above the
     * horizon (obstacles; the model's steep gradation), degrees. */
    double min_sun_distance_deg;
    double min_sky_elevation_deg;
    /* Fields appended after the first release. */
    int force; /* as in sunlit_compensation_params */
} sunlit_reconstruction_params;

/* Defaults: sky pixel (-1, -1) (the best suggestion), sky_radius_deg 1, cie_type 0, SUNLIT_SKY_CLEAR,
 * sun_index -1, min_sun_distance_deg 10, min_sky_elevation_deg 2, force 0. */
SUNLIT_API void sunlit_reconstruction_params_init(sunlit_reconstruction_params *params);

typedef struct sunlit_reconstruction {
    size_t size; /* sizeof(sunlit_reconstruction), set by its _init */
    int cie_type;                    /* used (given or best fitting) */
    /* RMS of ln(map / model) of that type over the whole fit sample about
     * the open sky's k (smooth obstacles included, so a sky no type
     * describes is reported), 0 if not fitted. */
    double cie_rms_log_error;
    int day_of_year;                 /* of the fitted local date */
    double zenith_luminance_nits;    /* L_z making the CIE sky give E_kh */
    double sky_u, sky_v;             /* the pixel used */
    double sky_elevation_deg, sky_sun_distance_deg;
    double sky_relative_luminance;   /* model L / L_z there (neighbourhood mean) */
    double sky_model_nits;           /* model L there, cd/m^2 */
    double sky_map_value;            /* map luminance there, map units */
    double nits_per_unit_before;     /* the map's */
    double nits_per_unit;            /* calibrated: sky_model_nits / sky_map_value */
    double sun_flux_measured_lx;     /* detected E_n * calibrated nits_per_unit */
    double sun_flux_corrected_lx;    /* IES E_dn */
    double sun_illuminance_h_measured_lx;
    double sun_illuminance_h_corrected_lx; /* IES E_dh */
    double sky_illuminance_h_measured_lx;  /* residual sky, calibrated */
    double sky_illuminance_h_model_lx;     /* IES E_kh */
    /* corrected / measured: multiply the sources by it in the calibrated
     * map (set nits_per_unit on the residual). */
    double scale;
    /* Fields appended after the first release. */
    unsigned warnings;                 /* sunlit_correction_warning flags */
    double open_sky_fraction;          /* as in sunlit_compensation */
    /* The sky pixel's neighbourhood: |ln(map / fitted model)| and the
     * spread of ln(map / model) (texture) in ln units. */
    double sky_pixel_log_error;
    double sky_pixel_texture;
    int sun_clipped;                   /* the sun source's clipped flag */
    /* The scale the model asked for; differs from scale only when a
     * clipped sun was kept instead of scaled down. */
    double scale_model;
    int sun_index;                   /* the source taken as the sun */
    /* The classification the correction followed; when it is not daylight
     * (and force is 0) scale is 1 and scale_model says what the model asked
     * (SUNLIT_CORRECT_WARN_NOT_DAYLIGHT). */
    sunlit_scene_kind scene_kind;
    double scene_confidence;
    /* Angle between the model sun at the given time and rotation and the
     * detected sun, degrees (SUNLIT_CORRECT_WARN_SUN_POSITION_MISMATCH above
     * SUNLIT_CORRECT_SUN_MISMATCH_DEG). */
    double sun_position_mismatch_deg;
} sunlit_reconstruction;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_reconstruction_init(sunlit_reconstruction *value);

/* The paper's second correction. The map is classified first, as for
 * compensation: a map that is not daylight with a sun keeps scale 1 (and
 * SUNLIT_CORRECT_WARN_NOT_DAYLIGHT) unless params->force, and when the
 * model has no answer for it (a lamp higher than the sun gets on the
 * date, a night) the result is still given, with scale_model 0 and the
 * map's own nits_per_unit. With the given time and rotation putting the
 * model sun more than SUNLIT_CORRECT_SUN_MISMATCH_DEG from the detected
 * one, SUNLIT_CORRECT_WARN_SUN_POSITION_MISMATCH (the fit, if asked, then
 * moved them: see fit). SUNLIT_ERROR_NO_SOLUTION when the fit has
 * none, the model sun is at or below the horizon at the time used (IES has
 * no daylight), or the sky pixel's map value is not positive, for a map the
 * correction applies to;
 * SUNLIT_ERROR_INVALID_ARGUMENT for a sky pixel outside [0, 1], too low or
 * too near the sun. Physical bounds are always checked and reported in
 * `warnings`, not as failures: a measured sun above the date's
 * extraterrestrial illuminance, a clipped sun (never scaled down: scale
 * is then at least 1), an RMS log error of the CIE type above
 * SUNLIT_CORRECT_POOR_FIT_RMS_LOG, a sky pixel that is not open sky, and
 * an open-sky fraction below SUNLIT_CORRECT_MIN_OPEN_SKY_FRACTION.
 * The parts are separate arguments (no public struct nests another): solar
 * (NULL: defaults), time (required) and fit_params (NULL: defaults) as for
 * sunlit_correct_fit_sun, params (NULL: defaults); fit (may be NULL)
 * receives the sun fit and daylight (may be NULL) the IES levels at the
 * model sun (sunlit_daylight_compute of its elevation, day_of_year and
 * params->condition). Every struct given must have its size set by its
 * _init; on failure no output is touched. Thread-safe. */
SUNLIT_API sunlit_status sunlit_correct_reconstruct(const sunlit_image *map,
                                                    const sunlit_extraction *extraction,
                                                    const sunlit_solar_params *solar,
                                                    const sunlit_datetime *time,
                                                    const sunlit_sun_fit_params *fit_params,
                                                    const sunlit_reconstruction_params *params,
                                                    sunlit_reconstruction *out,
                                                    sunlit_sun_fit *fit,
                                                    sunlit_daylight *daylight);

/* ---- the environment: the panorama and its parallel lights (module environment) ---- */

/* What a renderer lights a scene with, built in memory from a panorama and
 * (optionally) its extraction, with no file in between:
 *   - the lighting map: the residual (the extraction applied: the sources'
 *     pixels replaced) or, with no extraction, the map itself;
 *   - what camera rays see: always the original map, so the background
 *     keeps its sun;
 *   - the parallel lights: one per source of the extraction, in world
 *     space, each a cone of its disc's angular radius (disc_radius_deg,
 *     the disc that casts the shadow; 0 = a delta light) carrying its RGB
 *     irradiance at normal incidence;
 *   - the importance sampler of the lighting map over luminance x solid
 *     angle (docs/rendering.md, "The environment").
 * Pixels follow the validity rule of the analyses (docs/detection.md,
 * "Which pixels count"): NaN, Inf and pixels of negative luminance are
 * black, negative channels of the others are 0, in the lookups and the
 * sampler's weights alike. Lookups take the nearest pixel by default, so
 * the density is constant over each pixel and matches the lookup exactly;
 * under Linear or Cubic interpolation (sunlit_environment_params.
 * interpolation) every lookup reads the interpolated map and the density,
 * still constant per pixel, covers the interpolation's footprint.
 *
 * Frames: the panorama's own directions (the image frame, that of
 * sunlit_equirect_direction and of sunlit_source.direction) become world
 * directions through a rotation R: world = R * image. Blender's world
 * Mapping node (type Point) with Z rotation theta shows the pixel at image
 * direction d along Rz(-theta) d (see "HDRI azimuth" in the correct
 * section): R = Rz(-theta), which sunlit_environment_rotation_z builds, and
 * a source at image azimuth A is lit from world azimuth A + theta. A
 * Mapping node of type Texture applies the inverse: take -theta.
 *
 * Units: radiance in map units (cd/m^2 times 1 / nits_per_unit), times the
 * strength; irradiance in map units x sr; pdf_w per steradian. */
typedef struct sunlit_environment sunlit_environment;

/* The largest environment strength, the figure of the lamps' bound on
 * colour x power (sunlit_lamp_params): it keeps everything the environment
 * computes in double finite (a map's power is at most 4 pi x FLT_MAX =
 * 4.3e39 per unit strength, the lights' irradiance likewise) and leaves
 * eight orders of magnitude below FLT_MAX for a map of pixels about 1.
 * Below it a bright map can still pass float in the integrator (pixel x
 * strength x the path's factors): those terms are dropped and counted
 * (sunlit_render_stats.dropped_contributions). */
#define SUNLIT_ENVIRONMENT_MAX_STRENGTH 1e30

typedef struct sunlit_environment_params {
    size_t size;         /* sizeof(sunlit_environment_params), set by _init */
    /* world = rotation * image direction; row-major 3x3, orthonormal with
     * determinant +1 (within 1e-6). */
    double rotation[9];
    /* Multiplies everything: the map (lighting and camera) and the lights;
     * Blender's Background Strength. In [0, SUNLIT_ENVIRONMENT_MAX_STRENGTH].
     * The product with a pixel is carried in float by the integrator: a
     * pixel x strength past FLT_MAX (3.4e38) lights nothing and is counted
     * in sunlit_render_stats.dropped_contributions. */
    double strength;
    /* 1: light with the residual and the parallel lights (when an
     * extraction is given); 0: light with the original map and no lights,
     * the baseline "extraction off" (the extraction is then ignored). */
    int use_extraction;
    /* The correction's scale (sunlit_compensation.scale,
     * sunlit_reconstruction.scale): multiplies the lights' irradiance, as
     * sunlit_correct_scaled_sources applies it, and what camera rays see of
     * the sources (the pixels the extraction changed become residual +
     * scale x (original - residual)), so that a mirror reflects the sun
     * that lights the scene. The lighting map is not scaled. Finite, >= 0. */
    double source_scale;
    /* How every lookup of the map reads it (camera rays, escaped rays and
     * the sampler's rgb alike): Blender's Environment Texture
     * interpolation, a sunlit_texture_interpolation value (declared with
     * the textures below) with Cycles' meanings: SUNLIT_INTERPOLATION_CLOSEST
     * (1, the default) the pixel containing the direction; _LINEAR (0)
     * bilinear between the four pixel centres around it; _CUBIC (2) and
     * _SMART (3) the uniform cubic B-spline over 4 x 4 centres (Smart is
     * Cubic, as Cycles' CPU kernel reads it). Both axes wrap periodically,
     * as Cycles' environment image does (docs/rendering.md, "The
     * environment"). Under Linear and Cubic the sampler's weights cover
     * the interpolation's footprint, so that every direction with radiance
     * has a density > 0. The parallel lights are not affected. */
    int interpolation;
} sunlit_environment_params;

/* Defaults: identity rotation, strength 1, use_extraction 1, source_scale
 * 1, interpolation SUNLIT_INTERPOLATION_CLOSEST. */
SUNLIT_API void sunlit_environment_params_init(sunlit_environment_params *params);

/* R = Rz(-hdri_rotation_deg) (row-major) for a panorama shown with
 * Blender's Mapping node Z rotation (type Point) of hdri_rotation_deg, the
 * "HDRI azimuth" of the correct section. Pure, thread-safe. */
SUNLIT_API void sunlit_environment_rotation_z(double hdri_rotation_deg, double rotation[9]);

/* A panorama seen through a general Blender Mapping node, resampled into
 * the world frame: *out (out_width x out_height, both 0 for the map's own
 * size; the map's nits_per_unit; the caller destroys it) holds at each
 * pixel, of world direction d at its centre,
 * the map's value at the image direction normalize(linear * d + offset)
 * (linear row-major 3 x 3, both finite; any matrix, singular or not),
 * read with `interpolation` (a sunlit_texture_interpolation: Cycles'
 * Closest, Linear, Cubic; Smart = Cubic) and both axes wrapped, under
 * the validity rule (invalid pixels black, negative channels 0). That is
 * how Cycles' Environment Texture reads a vector from a Mapping node
 * (Point: linear = R S, offset = location; Texture: linear = S^-1 R^T,
 * offset = -S^-1 R^T location; Vector: R S, offset 0; Normal: R S^-1,
 * offset 0, with R the Euler XYZ rotation Rz Ry Rx and S the diagonal
 * scale). The result lights a scene as a map with the identity rotation.
 * A direction whose vector is 0 reads Cycles' (u, v) of a zero vector.
 * For a rigid mapping (linear a positive multiple of a rotation, offset 0)
 * sunlit_environment_params.rotation = that rotation's transpose gives the
 * same picture without resampling. A result finer than the map keeps
 * the resampling's own blur (the environment's lookup on top of the
 * texture's) small against the map's pixels. SUNLIT_ERROR_INVALID_ARGUMENT
 * for a NULL argument, a non-finite entry, an unknown interpolation, or
 * one size 0 and not the other, a negative one or over 2^31 pixels.
 * Thread-safe. */
SUNLIT_API sunlit_status sunlit_equirect_remap(const sunlit_image *map, const double linear[9],
                                               const double offset[3], int interpolation,
                                               int out_width, int out_height,
                                               sunlit_image **out);

/* Build an environment from `map` (any size from 1 x 1 to 2^31 pixels)
 * and `extraction` (from sunlit_detect on that map, or NULL for none);
 * params NULL = the defaults. Lights: sunlit_correct_scaled_sources(extraction,
 * source_scale) (so a source of implausible colour takes its luminance in
 * daylight_rgb), times strength, directions rotated once into the world.
 * Ownership: everything needed is copied; map and extraction may be
 * destroyed right after the call. Memory: 12 bytes per pixel for the
 * lighting map, 4 bytes per pixel of sampling data (plus 24 bytes per row),
 * and 20 bytes per pixel the extraction changed. A map that gives no light
 * (black, or only invalid pixels) is accepted: its sampler reports zero
 * power. SUNLIT_ERROR_INVALID_ARGUMENT for a NULL map or out, an
 * extraction of another map's size, a rotation that is not one, a
 * strength outside [0, SUNLIT_ENVIRONMENT_MAX_STRENGTH], or a negative or
 * non-finite source scale. *out receives a new
 * handle the caller destroys. Thread-safe (no shared state). */
SUNLIT_API sunlit_status sunlit_environment_create(const sunlit_image *map,
                                                   const sunlit_extraction *extraction,
                                                   const sunlit_environment_params *params,
                                                   sunlit_environment **out);

SUNLIT_API void sunlit_environment_destroy(sunlit_environment *environment);
/* Reference counting, as for images: _destroy releases the creator's
 * reference; a scene retains the environment it is given. Thread-safe. */
SUNLIT_API void sunlit_environment_retain(sunlit_environment *environment);
SUNLIT_API void sunlit_environment_release(sunlit_environment *environment);

/* What an environment holds (plain data; start with
 * sunlit_environment_info_init). */
typedef struct sunlit_environment_info {
    size_t size;            /* sizeof(sunlit_environment_info), set by _init */
    int width, height;      /* of the map */
    int light_count;
    int uses_extraction;    /* 1: lighting is the residual plus the lights */
    double nits_per_unit;   /* the map's: cd/m^2 per map unit */
    /* Light selection: the lighting map's power, strength x sum of
     * luminance x pixel solid angle (map units x sr, the integral of
     * luminance over the sphere: 0 for a map that gives no light), and the
     * lights' power, the sum of the luminance of their irradiance (the same
     * unit). camera_map_power is the same integral over what camera rays
     * see (the original map). */
    double map_power;
    double lights_power;
    double camera_map_power;
    int64_t changed_pixels;  /* pixels where camera rays and lighting differ */
    size_t sampler_bytes;    /* the sampling tables */
    size_t total_bytes;      /* everything the handle holds */
} sunlit_environment_info;

SUNLIT_API void sunlit_environment_info_init(sunlit_environment_info *info);
/* Fill *info (its size set by _init). Thread-safe (const). */
SUNLIT_API sunlit_status sunlit_environment_get_info(const sunlit_environment *environment,
                                                     sunlit_environment_info *info);

/* Radiance along world_dir (non-zero, finite; need not be unit), RGB,
 * strength applied: what lights the scene (camera_ray 0: the lighting
 * map, without the lights) or what a camera ray sees (camera_ray 1: the
 * original map), under the environment's interpolation (the nearest pixel
 * by default). Thread-safe (const). */
SUNLIT_API sunlit_status sunlit_environment_eval(const sunlit_environment *environment,
                                                 const double world_dir[3], int camera_ray,
                                                 double rgb[3]);

/* Draw a world direction from the lighting map in proportion to luminance
 * x pixel solid angle, from (u1, u2) in [0, 1) (1 is taken as the largest
 * number below it; NaN and numbers outside [0, 1] are refused): the row by the marginal,
 * the pixel by its row's cdf, uniform in solid angle inside the pixel.
 * dir_out: unit; rgb_out: the lighting radiance there (as
 * sunlit_environment_eval with camera_ray 0); *pdf_w_out: the density per
 * steradian, equal to sunlit_environment_pdf(dir_out) exactly. A map that
 * gives no light gives dir (0, 0, 1), rgb 0 and pdf 0 (never NaN). Every
 * pixel of positive luminance has a positive density. Thread-safe
 * (const). */
SUNLIT_API sunlit_status sunlit_environment_sample(const sunlit_environment *environment,
                                                   double u1, double u2, double dir_out[3],
                                                   double rgb_out[3], double *pdf_w_out);

/* The density per steradian with which sunlit_environment_sample draws
 * world_dir (non-zero, finite): the pixel's probability over its solid
 * angle; 0 for black pixels and for a map that gives no light. It
 * integrates to 1 over the sphere. Thread-safe (const). */
SUNLIT_API sunlit_status sunlit_environment_pdf(const sunlit_environment *environment,
                                                const double world_dir[3], double *pdf_w);

/* One parallel light, world space (plain data; start with
 * sunlit_environment_light_init). */
typedef struct sunlit_environment_light {
    size_t size;                /* sizeof(sunlit_environment_light), set by _init */
    double direction[3];        /* unit, towards the light, world frame */
    /* At normal incidence, map units x sr, strength and source_scale
     * applied: the light a plane facing it receives (for a cone as for a
     * delta). */
    double irradiance_rgb[3];
    /* The cone's half-angle, degrees: the source's disc_radius_deg; 0 =
     * a delta light (sharp shadows). */
    double cone_half_angle_deg;
    double solid_angle_sr;      /* 2 pi (1 - cos(half-angle)); 0 for a delta */
    /* Uniform radiance inside the cone, irradiance / (pi sin^2(half-angle))
     * (a uniform disc of that radiance gives exactly irradiance_rgb at
     * normal incidence); 0 for a delta. */
    double radiance_rgb[3];
    double power;               /* luminance of irradiance_rgb (>= 0): selection */
    int source_index;           /* in the extraction (brightest first) */
    int is_sun;                 /* the source's is_sun */
} sunlit_environment_light;

SUNLIT_API void sunlit_environment_light_init(sunlit_environment_light *light);

/* The number of parallel lights (0 for a NULL handle, with no extraction,
 * or with use_extraction 0). Thread-safe (const). */
SUNLIT_API int sunlit_environment_light_count(const sunlit_environment *environment);

/* Copy light `index` into *out (its size set by _init). Thread-safe. */
SUNLIT_API sunlit_status sunlit_environment_get_light(const sunlit_environment *environment,
                                                      int index, sunlit_environment_light *out);

/* Sample light `index` from (u1, u2) in [0, 1): a direction uniform in
 * solid angle inside its cone (the axis itself for a delta), into dir_out
 * (unit, world), the estimator's weight radiance / pdf_w into weight_rgb
 * (for a delta: the irradiance, since a delta has no density; the
 * contribution to a surface is f_r cos(theta) weight_rgb either way) and
 * pdf_w (1 / solid_angle_sr; 0 marks a delta, which no other strategy can
 * reach). Thread-safe (const). */
SUNLIT_API sunlit_status sunlit_environment_light_sample(const sunlit_environment *environment,
                                                         int index, double u1, double u2,
                                                         double dir_out[3],
                                                         double weight_rgb[3], double *pdf_w);

/* For a ray that hits light `index` by another strategy (BSDF sampling):
 * its radiance along world_dir (non-zero, finite), radiance_rgb inside
 * the cone and 0 outside it or for a delta, and the density
 * sunlit_environment_light_sample would have drawn it with (pdf_w, may be
 * NULL; same rule). Thread-safe (const). */
SUNLIT_API sunlit_status sunlit_environment_light_eval(const sunlit_environment *environment,
                                                       int index, const double world_dir[3],
                                                       double radiance_rgb[3], double *pdf_w);


/* ---- textures and shading programs (module shading) ---------------------- */

/* A material's inputs can vary over the surface: a shading program, run at
 * every hit from the hit's attributes (UV maps, tangents, colour
 * attributes, positions, normals, the viewing direction), computes values
 * into registers, and the material's fields read them (sunlit_material_params'
 * *_input fields). This is the split of pbrt-v4 (Material::GetBSDF with a
 * texture evaluator) and Mitsuba 3 (BSDF(si)): a material is a compiled
 * description of its inputs plus a BSDF model, turned into a BSDF per hit.
 *
 * The programs are what Blender's shader node graphs compile to (the
 * add-on's compiler, docs/addon.md, "Node graphs"): every opcode below is one
 * node, or one mode of it, with the formula Blender and Cycles give it
 * (intern/cycles/kernel/svm/, a header per node), cited at each opcode in
 * native/src/shading/. Values are float4 registers (colours RGBA, vectors
 * XYZ and 0, scalars in .x).
 *
 * Image textures are held by OpenImageIO's TextureSystem and its image
 * cache (read on demand, thread-safe; 8-bit images stay 8-bit in memory);
 * an untiled image, pinned whole in the cache on its first lookup, is
 * filtered by the library itself with Cycles' CPU interpolation (faster
 * than the TextureSystem's per-call tile search, and Cycles' numbers
 * exactly); a tiled file is filtered by the TextureSystem (docs/rendering.md,
 * "Textures"). */

/* An image texture (reference counted; caller destroys). */
typedef struct sunlit_texture sunlit_texture;

/* How the stored values become the texture's output (Blender's image
 * colour space). */
typedef enum sunlit_texture_colorspace {
    /* sRGB-encoded colour: interpolated as stored, then decoded (IEC
     * 61966-2-1), as Cycles does with 8-bit sRGB images. Alpha is not
     * decoded. */
    SUNLIT_TEXTURE_SRGB = 0,
    /* Scene-linear colour (EXR, HDR, "Linear Rec.709"): as stored. */
    SUNLIT_TEXTURE_LINEAR = 1,
    /* Non-colour data (normal maps, roughness, ORM): as stored. */
    SUNLIT_TEXTURE_DATA = 2
} sunlit_texture_colorspace;

/* How the file's alpha relates to its colour (Blender's alpha mode). */
typedef enum sunlit_texture_alpha {
    SUNLIT_TEXTURE_ALPHA_STRAIGHT = 0,      /* colour not multiplied by alpha */
    /* Colour multiplied by alpha in the file: divided by it after the
     * lookup (where alpha > 0), so the output is straight. */
    SUNLIT_TEXTURE_ALPHA_PREMULTIPLIED = 1,
    /* The alpha channel holds other data (packed masks): returned as is,
     * and colour as stored. */
    SUNLIT_TEXTURE_ALPHA_CHANNEL_PACKED = 2,
    SUNLIT_TEXTURE_ALPHA_IGNORE = 3         /* alpha reads 1 */
} sunlit_texture_alpha;

typedef struct sunlit_texture_params {
    size_t size; /* set by sunlit_texture_params_init */
    /* An image file OpenImageIO reads (PNG, JPEG, TGA, TIFF, EXR, HDR, ...;
     * UTF-8). NULL when the pixels are given below. */
    const char *path;
    /* Or pixels in memory (Blender's generated, packed-and-decoded or
     * painted images), copied at create: width x height pixels of
     * `channels` (1..4) values, rows from the BOTTOM of the image up
     * (Blender's order), as float (bits_per_channel 32) or as bytes
     * (bits_per_channel 8: value / 255; kept 8-bit in memory). */
    int width, height, channels;
    int bits_per_channel;
    const void *pixels;
    sunlit_texture_colorspace colorspace;
    sunlit_texture_alpha alpha;
} sunlit_texture_params;

/* Defaults: no file, no pixels, SRGB, STRAIGHT. */
SUNLIT_API void sunlit_texture_params_init(sunlit_texture_params *params);

/* A new texture (caller destroys). A file is opened and its header read
 * here, so a missing, unreadable or non-image file fails now with a
 * message naming it (SUNLIT_ERROR_IO / SUNLIT_ERROR_FORMAT); its pixels are
 * read on demand, tile by tile, by the shared texture cache. */
SUNLIT_API sunlit_status sunlit_texture_create(const sunlit_texture_params *params,
                                               sunlit_texture **out);
SUNLIT_API void sunlit_texture_destroy(sunlit_texture *texture);
/* Reference counting (programs retain their textures). Thread-safe. */
SUNLIT_API void sunlit_texture_retain(sunlit_texture *texture);
SUNLIT_API void sunlit_texture_release(sunlit_texture *texture);

/* Blender's Image Texture interpolation (Cycles' meanings: Closest = the
 * nearest texel, Linear = bilinear, Cubic and Smart = uniform cubic
 * B-spline, as Cycles' CPU kernel). */
typedef enum sunlit_texture_interpolation {
    SUNLIT_INTERPOLATION_LINEAR = 0,
    SUNLIT_INTERPOLATION_CLOSEST = 1,
    SUNLIT_INTERPOLATION_CUBIC = 2,
    SUNLIT_INTERPOLATION_SMART = 3
} sunlit_texture_interpolation;

/* Blender's Image Texture extension: what lies outside [0, 1]. */
typedef enum sunlit_texture_extension {
    SUNLIT_EXTENSION_REPEAT = 0, /* periodic */
    SUNLIT_EXTENSION_EXTEND = 1, /* the edge texels */
    SUNLIT_EXTENSION_CLIP = 2,   /* transparent black */
    SUNLIT_EXTENSION_MIRROR = 3  /* reflected every period */
} sunlit_texture_extension;

/* The texture's RGBA at Blender coordinates (u, v) (v = 0 the bottom
 * row), after interpolation, colour-space decoding and alpha handling: what
 * an Image Texture node outputs (Color, Alpha). Thread-safe. */
SUNLIT_API sunlit_status sunlit_texture_lookup(const sunlit_texture *texture, double u,
                                               double v,
                                               sunlit_texture_interpolation interpolation,
                                               sunlit_texture_extension extension,
                                               double rgba[4]);

/* The image's size and storage as the texture cache holds it. */
typedef struct sunlit_texture_info {
    size_t size; /* set by sunlit_texture_info_init */
    int width, height, channels;
    int bits_per_channel;   /* as stored in memory: 8, 16 or 32 */
    int64_t image_bytes;    /* width x height x channels x bits / 8 */
} sunlit_texture_info;
SUNLIT_API void sunlit_texture_info_init(sunlit_texture_info *info);
SUNLIT_API sunlit_status sunlit_texture_get_info(const sunlit_texture *texture,
                                                 sunlit_texture_info *info);

/* Bytes of pixels the shared texture cache holds now (OpenImageIO's
 * stat:cache_memory_used), for memory budgets. Thread-safe. */
SUNLIT_API sunlit_status sunlit_texture_cache_memory(int64_t *bytes);

/* What an INPUT opcode reads at the hit (world frame unless named). */
typedef enum sunlit_shader_input {
    SUNLIT_INPUT_POSITION = 0,          /* the hit point, world (Geometry > Position) */
    SUNLIT_INPUT_NORMAL = 1,            /* the interpolated (shading) normal, towards the viewer's side of the face */
    SUNLIT_INPUT_GEOMETRIC_NORMAL = 2,  /* the face normal, same side */
    SUNLIT_INPUT_INCOMING = 3,          /* unit, from the hit towards the viewer (Geometry > Incoming) */
    SUNLIT_INPUT_UV = 4,                /* the mesh's default UV map (x, y, 0) */
    SUNLIT_INPUT_OBJECT = 5,            /* the hit in the object's frame (Texture Coordinate > Object) */
    SUNLIT_INPUT_GENERATED = 6,         /* the object-frame hit in its texture space, [0, 1]^3 over the bounding box */
    SUNLIT_INPUT_BACKFACING = 7,        /* 1 when the ray hit the face's back, else 0 */
    SUNLIT_INPUT_OBJECT_NORMAL = 8,     /* the shading normal in the object's frame */
    SUNLIT_INPUT_COUNT
} sunlit_shader_input;

/* The operations. Registers: in[k] are read (-1: zero), out is written. */
typedef enum sunlit_shader_opcode {
    /* out = constant. */
    SUNLIT_OP_CONSTANT = 0,
    /* out = the hit's value named by mode (sunlit_shader_input).
     * constant[0] = 1 or 2 reads it at the hit moved a pixel's footprint
     * along the surface in one of two directions (the height samples of
     * a Bump, as Cycles' ray differentials give them); 0 at the hit. */
    SUNLIT_OP_INPUT = 1,
    /* out = the mesh attribute attribute_names[resource] at the hit,
     * interpolated (mode 0: a generic one, e.g. a UV map (x, y, 0, 0) or a
     * colour attribute (r, g, b, a); mode 1: the tangent of that UV map,
     * world frame, w its bitangent sign); missing: (0, 0, 0, 0), as Cycles.
     * constant[0]: the shift, as INPUT's. */
    SUNLIT_OP_ATTRIBUTE = 2,
    /* out = textures[resource] at in[0].xy (Blender UV), mode =
     * interpolation | extension << 4: (r, g, b, alpha). With mode bit 8
     * (UDIM tiles), resource is instead an offset into data: a count n,
     * then n pairs (tile number, texture index); the tile 1001 + floor(u)
     * + 10 floor(v) is looked up at the fractional UV, and a UV on no
     * tile reads (0, 0, 0, 0). */
    SUNLIT_OP_IMAGE = 3,
    /* out.x = Math node operation `mode` (sunlit_math_operation) of
     * in[0].x, in[1].x, in[2].x; constant[0] != 0 clamps to [0, 1]. */
    SUNLIT_OP_MATH = 4,
    /* out = Vector Math operation `mode` (sunlit_vector_math_operation) of
     * in[0], in[1], in[2] (xyz) and the scale in[3].x. */
    SUNLIT_OP_VECTOR_MATH = 5,
    /* out.rgb = Mix (colour) blend `mode` (sunlit_blend_mode) of in[1]
     * (A) and in[2] (B) by factor in[0].x (clamped to [0, 1] first when
     * constant[0] != 0); constant[1] != 0 clamps the result; alpha from A. */
    SUNLIT_OP_MIX_COLOR = 6,
    /* out = in[1] + (in[2] - in[1]) * in[0] per component (Mix float and
     * vector, the vector factor per component; a scalar factor is given as
     * a register with it in every component). */
    SUNLIT_OP_MIX_LINEAR = 7,
    /* out[k] = in[k][c_k]: component c_k = (mode >> 2k) & 3 of register
     * in[k] (-1: 0). Separate and Combine nodes. */
    SUNLIT_OP_SWIZZLE = 8,
    /* Colour models on in[0].rgb, mode: 0 RGB -> HSV, 1 HSV -> RGB, 2 RGB ->
     * HSL, 3 HSL -> RGB (Blender's rgb_to_hsv and hsl, hue in [0, 1]). */
    SUNLIT_OP_COLOR_MODEL = 9,
    /* Hue/Saturation/Value: in[0] = (hue, saturation, value, factor),
     * in[1] the colour. */
    SUNLIT_OP_HUE_SATURATION = 10,
    /* Bright/Contrast: in[0] colour, in[1] = (bright, contrast). */
    SUNLIT_OP_BRIGHT_CONTRAST = 11,
    /* Gamma: in[0] colour, in[1].x gamma (channels > 0 only). */
    SUNLIT_OP_GAMMA = 12,
    /* Invert: in[0].x factor, in[1] colour. */
    SUNLIT_OP_INVERT = 13,
    /* Map Range (float): in[0].x value, in[1] = (from min, from max, to
     * min, to max), in[2].x steps; mode 0 linear, 1 stepped, 2 smoothstep,
     * 3 smootherstep; constant[0] != 0 clamps (linear and stepped). */
    SUNLIT_OP_MAP_RANGE = 14,
    /* Clamp: in[0].x value, in[1] = (min, max); mode 0 min-max, 1 range
     * (either order). */
    SUNLIT_OP_CLAMP = 15,
    /* ColorRamp: in[0].x the factor, clamped to [0, 1]; data[resource ..]
     * holds constant[0] (2 .. 4096) RGBA samples of the ramp at factors
     * k / (count - 1) (the add-on samples Blender's own ColorRamp.evaluate,
     * as Cycles bakes its ramp table); mode 0 linear between samples, 1 the
     * sample at or below (Constant interpolation). out = (r, g, b, alpha). */
    SUNLIT_OP_COLOR_RAMP = 16,
    /* Curves (RGB Curves, Vector Curves, Float Curve): data[resource ..]
     * holds constant[0] (2 .. 4096) RGBA samples of the per-channel curves
     * at x = constant[1] + k / (count - 1) (constant[2] - constant[1]),
     * each channel of in[1] looked up in its own column, linear between
     * samples and extrapolated along the end segments (Cycles'
     * rgb_ramp_lookup with extrapolation); out = in[1] + in[0].x (curve -
     * in[1]) for x, y, z; out.w = in[1].w. */
    SUNLIT_OP_CURVES = 17,
    /* Normal Map: in[0] the map's colour, in[1].x the strength; mode
     * 0 tangent space (the tangent attribute_names[resource]), 1 object, 2
     * world (colour * 2 - 1 in each), 3 Blender object and 4 Blender world
     * (y and z negated); out the shading normal, world, unit. */
    SUNLIT_OP_NORMAL_MAP = 18,
    /* Fresnel: in[0].x the IOR, in[1] a normal (-1: the shading normal). */
    SUNLIT_OP_FRESNEL = 19,
    /* Layer Weight: in[0].x the blend, in[1] a normal (-1: shading);
     * out = (fresnel, facing). */
    SUNLIT_OP_LAYER_WEIGHT = 20,
    /* Mapping: in[0] the vector, in[1] location, in[2] rotation (XYZ Euler,
     * radians), in[3] scale; mode 0 point, 1 texture, 2 vector, 3 normal. */
    SUNLIT_OP_MAPPING = 21,
    /* Checker Texture: in[0] vector, in[1] colour 1, in[2] colour 2, in[3].x
     * scale; out = colour, out.w the factor. */
    SUNLIT_OP_CHECKER = 22,
    /* Gradient Texture: in[0] vector; mode 0 linear, 1 quadratic, 2 easing,
     * 3 diagonal, 4 spherical, 5 quadratic sphere, 6 radial; out.x. */
    SUNLIT_OP_GRADIENT = 23,
    /* Procedural textures, 3D, as Blender defines them (Cycles
     * kernel/svm/noise_texture.h, voronoi.h, wave.h, brick.h, musgrave.h;
     * native/src/shading/procedural.c). */
    /* Noise: in[0] vector, in[1] = (scale, detail, roughness, distortion),
     * in[2].x lacunarity (Blender 4.0+; 2 before); mode bit 0: normalize
     * (always on before 4.0). out = (colour r, g, b, factor). */
    SUNLIT_OP_NOISE = 24,
    /* Voronoi F1: in[0] vector, in[1] = (scale, randomness, Minkowski
     * exponent); mode = metric (0 Euclidean, 1 Manhattan, 2 Chebychev, 3
     * Minkowski) | output << 4 (0: (colour, distance), 1: (position,
     * distance)) | hash << 8 (0: Blender before 5.0; 1: 5.0 and later,
     * whose cell hash changed, so the pattern differs). */
    SUNLIT_OP_VORONOI = 25,
    /* Wave: in[0] vector, in[1] = (scale, distortion, detail, detail
     * scale), in[2] = (detail roughness, phase offset); mode = type (0
     * bands, 1 rings) | direction << 4 (bands: 0 X, 1 Y, 2 Z, 3 diagonal;
     * rings: 0 X, 1 Y, 2 Z, 3 spherical) | profile << 8 (0 sine, 1 saw, 2
     * triangle). out = (colour, factor). */
    SUNLIT_OP_WAVE = 26,
    /* Brick: in[0] vector, in[1] colour 1, in[2] colour 2, in[3] mortar
     * colour; constant = (offset, offset frequency, squash, squash
     * frequency); data[resource .. + 6] = (scale, mortar size, mortar
     * smooth, bias, brick width, row height). out = (colour, factor). */
    SUNLIT_OP_BRICK = 27,
    /* Musgrave (Blender before 4.1): in[0] vector, in[1] = (scale, detail,
     * dimension, lacunarity), in[2] = (offset, gain); mode 0 fBM, 1
     * multifractal, 2 ridged multifractal, 3 hybrid multifractal, 4
     * hetero terrain. out.x. */
    SUNLIT_OP_MUSGRAVE = 28,
    /* Bump (Cycles svm_node_set_bump): in[0] = (height at the hit, at
     * shift 1, at shift 2) (the height's ops emitted three times, the
     * copies' INPUT and ATTRIBUTE ops shifted), in[1] = (strength,
     * distance), in[2] the normal to perturb (-1: the shading normal;
     * a Normal Map's output chains); mode 1 inverts. out the normal. */
    SUNLIT_OP_BUMP = 29,
    /* Tangent (Cycles svm_node_tangent; Geometry > Tangent is mode 2 on
     * the Generated coordinates): out = N x normalize(D x N), N the
     * interpolated normal on the viewer's side, D in the world frame.
     * Modes 0, 1, 2: radial about the object's X, Y, Z axis through in[0]
     * (the generated coordinates g): D = (0, -(g.z - 0.5), g.y - 0.5),
     * (-(g.z - 0.5), 0, g.x - 0.5), (-(g.y - 0.5), g.x - 0.5, 0) in the
     * object frame, taken to the world as normals are; mode 3: D = in[0],
     * already in the world frame (a UV map's tangent, ATTRIBUTE mode 1).
     * A zero D gives (0, 0, 0). Appended in 0.3. */
    SUNLIT_OP_TANGENT = 30,
    SUNLIT_OP_COUNT
} sunlit_shader_opcode;

/* The Math node's operations, numbered as this header lists them (the
 * add-on maps Blender's names). */
typedef enum sunlit_math_operation {
    SUNLIT_MATH_ADD = 0, SUNLIT_MATH_SUBTRACT, SUNLIT_MATH_MULTIPLY, SUNLIT_MATH_DIVIDE,
    SUNLIT_MATH_MULTIPLY_ADD, SUNLIT_MATH_POWER, SUNLIT_MATH_LOGARITHM, SUNLIT_MATH_SQRT,
    SUNLIT_MATH_INVERSE_SQRT, SUNLIT_MATH_ABSOLUTE, SUNLIT_MATH_EXPONENT, SUNLIT_MATH_MINIMUM,
    SUNLIT_MATH_MAXIMUM, SUNLIT_MATH_LESS_THAN, SUNLIT_MATH_GREATER_THAN, SUNLIT_MATH_SIGN,
    SUNLIT_MATH_COMPARE, SUNLIT_MATH_SMOOTH_MIN, SUNLIT_MATH_SMOOTH_MAX, SUNLIT_MATH_ROUND,
    SUNLIT_MATH_FLOOR, SUNLIT_MATH_CEIL, SUNLIT_MATH_TRUNC, SUNLIT_MATH_FRACT,
    SUNLIT_MATH_MODULO, SUNLIT_MATH_FLOORED_MODULO, SUNLIT_MATH_WRAP, SUNLIT_MATH_SNAP,
    SUNLIT_MATH_PINGPONG, SUNLIT_MATH_SINE, SUNLIT_MATH_COSINE, SUNLIT_MATH_TANGENT,
    SUNLIT_MATH_ARCSINE, SUNLIT_MATH_ARCCOSINE, SUNLIT_MATH_ARCTANGENT, SUNLIT_MATH_ARCTAN2,
    SUNLIT_MATH_SINH, SUNLIT_MATH_COSH, SUNLIT_MATH_TANH, SUNLIT_MATH_RADIANS,
    SUNLIT_MATH_DEGREES,
    SUNLIT_MATH_OPERATION_COUNT
} sunlit_math_operation;

typedef enum sunlit_vector_math_operation {
    SUNLIT_VMATH_ADD = 0, SUNLIT_VMATH_SUBTRACT, SUNLIT_VMATH_MULTIPLY, SUNLIT_VMATH_DIVIDE,
    SUNLIT_VMATH_MULTIPLY_ADD, SUNLIT_VMATH_CROSS_PRODUCT, SUNLIT_VMATH_PROJECT,
    SUNLIT_VMATH_REFLECT, SUNLIT_VMATH_REFRACT, SUNLIT_VMATH_FACEFORWARD,
    SUNLIT_VMATH_DOT_PRODUCT, SUNLIT_VMATH_DISTANCE, SUNLIT_VMATH_LENGTH, SUNLIT_VMATH_SCALE,
    SUNLIT_VMATH_NORMALIZE, SUNLIT_VMATH_ABSOLUTE, SUNLIT_VMATH_POWER, SUNLIT_VMATH_SIGN,
    SUNLIT_VMATH_MINIMUM, SUNLIT_VMATH_MAXIMUM, SUNLIT_VMATH_FLOOR, SUNLIT_VMATH_CEIL,
    SUNLIT_VMATH_FRACTION, SUNLIT_VMATH_MODULO, SUNLIT_VMATH_WRAP, SUNLIT_VMATH_SNAP,
    SUNLIT_VMATH_SINE, SUNLIT_VMATH_COSINE, SUNLIT_VMATH_TANGENT,
    SUNLIT_VMATH_OPERATION_COUNT
} sunlit_vector_math_operation;

/* Blender's colour blend modes (Mix node, MixRGB). */
typedef enum sunlit_blend_mode {
    SUNLIT_BLEND_MIX = 0, SUNLIT_BLEND_DARKEN, SUNLIT_BLEND_MULTIPLY, SUNLIT_BLEND_BURN,
    SUNLIT_BLEND_LIGHTEN, SUNLIT_BLEND_SCREEN, SUNLIT_BLEND_DODGE, SUNLIT_BLEND_ADD,
    SUNLIT_BLEND_OVERLAY, SUNLIT_BLEND_SOFT_LIGHT, SUNLIT_BLEND_LINEAR_LIGHT,
    SUNLIT_BLEND_DIFFERENCE, SUNLIT_BLEND_EXCLUSION, SUNLIT_BLEND_SUBTRACT, SUNLIT_BLEND_DIVIDE,
    SUNLIT_BLEND_HUE, SUNLIT_BLEND_SATURATION, SUNLIT_BLEND_COLOR, SUNLIT_BLEND_VALUE,
    SUNLIT_BLEND_MODE_COUNT
} sunlit_blend_mode;

typedef struct sunlit_shader_op {
    size_t size;      /* set by sunlit_shader_op_init; every op the same */
    int32_t opcode;   /* sunlit_shader_opcode */
    int32_t mode;     /* the opcode's variant (see each) */
    int32_t out;      /* register written, [0, register_count) */
    int32_t in[4];    /* registers read, or -1 */
    int32_t resource; /* texture, attribute or data index (see each) */
    float constant[4];
} sunlit_shader_op;

typedef struct sunlit_shader_program {
    size_t size; /* set by sunlit_shader_program_init */
    /* Run in order, op_count of them (1 .. 65536); the array's stride is
     * ops[0].size. */
    const sunlit_shader_op *ops;
    int op_count;
    int register_count;          /* 1 .. 1024 float4 registers, zero at the start */
    /* The textures IMAGE ops read by index (retained by the program). */
    sunlit_texture *const *textures;
    int texture_count;
    /* Mesh attributes ATTRIBUTE and NORMAL_MAP ops read by index, by name
     * (UTF-8; "" = the mesh's default UV map and its tangent). */
    const char *const *attribute_names;
    int attribute_count;
    const float *data;           /* ramp and curve tables (copied) */
    int64_t data_count;
    /* The fraction of the ray's footprint that Bump's height samples lie
     * apart (its surface offsets; Cycles reads them at P + w dP): Blender
     * 4.1+'s Bump Filter Width, default 0.1; Cycles before 4.1 took the
     * whole differential, 1. A finite difference over a whole footprint
     * flattens bumps finer than a few pixels. (0, 1]; default 1.
     * Appended in 0.3. */
    double bump_filter_width;
} sunlit_shader_program;

/* Defaults: CONSTANT 0 into register 0, no inputs (-1), resource 0. */
SUNLIT_API void sunlit_shader_op_init(sunlit_shader_op *op);
SUNLIT_API void sunlit_shader_program_init(sunlit_shader_program *program);

/* A compiled program (reference counted; caller destroys; the type is
 * declared with the materials, which read it). Every op is checked here
 * (its opcode, mode, registers, resource and data ranges), with a message
 * naming the op's index. */
SUNLIT_API sunlit_status sunlit_shader_create(const sunlit_shader_program *program,
                                              sunlit_shader **out);
SUNLIT_API void sunlit_shader_destroy(sunlit_shader *shader);
SUNLIT_API void sunlit_shader_retain(sunlit_shader *shader);
SUNLIT_API void sunlit_shader_release(sunlit_shader *shader);

/* A hit as the program sees it, for running a program outside a render
 * (tests, previews). Directions unit, world frame. */
typedef struct sunlit_shading_point {
    size_t size; /* set by sunlit_shading_point_init */
    double position[3], normal[3], geometric_normal[3], incoming[3];
    double uv[2];
    double object_position[3], generated[3], object_normal[3];
    int backfacing;
    /* The value of each of the program's attributes (attribute_count x 4),
     * and of their tangents (world, w the sign), or NULL (zeros). */
    const double *attributes;
    const double *tangents;
} sunlit_shading_point;
SUNLIT_API void sunlit_shading_point_init(sunlit_shading_point *point);

/* Run the program at `point` and copy its registers into
 * registers[register_count x 4]. Thread-safe. */
SUNLIT_API sunlit_status sunlit_shader_evaluate(const sunlit_shader *shader,
                                                const sunlit_shading_point *point,
                                                double *registers, int register_count);

/* ---- scenes: meshes, instances, materials and lamps (module scene) -------- */

/* A scene: what a render traces, built on the Embree device of its
 * sunlit_device. It holds
 *   - meshes: triangle geometry in its own (object) frame, from caller
 *     arrays, each built once into an Embree BVH;
 *   - instances: a mesh placed in the world by a 4x4 transform (Embree
 *     instancing: a thousand wheels share one mesh and one BVH);
 *   - materials: a list the triangles index into (per-triangle material
 *     index into the scene's list);
 *   - lamps: Blender's point, spot, area and sun lamps;
 *   - the environment (sunlit_environment): the panorama and its parallel
 *     lights; none = black.
 * Changes (add, replace, move, remove) are recorded and take effect at
 * sunlit_scene_commit, Embree's idiom: only what changed is rebuilt (a
 * moved instance rebuilds the top level only, a BVH over the instances'
 * boxes; a replaced mesh rebuilds its own BVH only). A render reads the
 * scene as committed when it started: changes may be staged while renders
 * run (they are not seen), but sunlit_scene_commit refuses
 * (SUNLIT_ERROR_INVALID_ARGUMENT) while a render of the scene is running
 * (started and not yet ended: cancel it or wait for it first), and
 * sunlit_scene_destroy must come after every render of it is destroyed.
 *
 * Ownership: mesh arrays are copied at add/replace (the caller may free
 * them after the call); materials, the environment and the BRDF tables
 * materials use are retained by the scene (the caller may destroy its
 * handles at once; the scene releases them when destroyed).
 *
 * Ids are small non-negative ints, stable for the life of the scene (a
 * removed id is not reused).
 *
 * Units: positions in scene units (metres in Blender; any scale from 1e-3
 * to 1e4 renders without self-intersection or leaks: ray origins are
 * offset by a few ULPs of the hit point, Waechter & Binder, "A Fast and
 * Robust Method for Avoiding Self-Intersection", Ray Tracing Gems, 2019,
 * ch. 6). Radiance in the environment's units (map units; cd/m^2 when
 * calibrated); lamps give their power in the same units x m^2 x sr
 * (docs/rendering.md, "Lamps"). */
typedef struct sunlit_scene sunlit_scene;

/* A new, empty scene on `device` (NULL = the library's default device,
 * made on first use). The device must outlive the scene. */
SUNLIT_API sunlit_status sunlit_scene_create(sunlit_device *device, sunlit_scene **out);
/* Free the scene, releasing what it retained. No render on it may be
 * running (destroy renders first). NULL is a no-op. */
SUNLIT_API void sunlit_scene_destroy(sunlit_scene *scene);

typedef enum sunlit_attribute_mode {
    SUNLIT_ATTRIBUTE_NONE = 0,       /* absent (flat shading; no UVs) */
    SUNLIT_ATTRIBUTE_PER_VERTEX = 1, /* one per vertex, interpolated */
    SUNLIT_ATTRIBUTE_PER_CORNER = 2  /* three per triangle (Blender's split normals) */
} sunlit_attribute_mode;

typedef enum sunlit_mesh_attribute_kind {
    SUNLIT_MESH_ATTRIBUTE_GENERIC = 0, /* a UV map, a colour attribute, any float attribute */
    /* The tangent of the UV map of the same name: x, y, z (object frame)
     * and the bitangent's sign, 4 components (Blender's calc_tangents,
     * MikkTSpace). A map without one gets a per-face tangent from its UV
     * derivatives at the hit. */
    SUNLIT_MESH_ATTRIBUTE_TANGENT = 1
} sunlit_mesh_attribute_kind;

typedef struct sunlit_mesh_attribute {
    size_t size;                    /* set by sunlit_mesh_attribute_init */
    const char *name;               /* UTF-8, what shading programs ask for */
    sunlit_mesh_attribute_kind kind;
    int components;                 /* 1 .. 4 (TANGENT: 4) */
    sunlit_attribute_mode mode;     /* PER_VERTEX or PER_CORNER */
    const float *data;              /* vertex_count or 3 x triangle_count x components */
} sunlit_mesh_attribute;

SUNLIT_API void sunlit_mesh_attribute_init(sunlit_mesh_attribute *attribute);

typedef struct sunlit_mesh_params {
    size_t size;                   /* set by sunlit_mesh_params_init */
    int64_t vertex_count;          /* 1 .. 2^31 - 1 */
    const float *positions;        /* vertex_count x 3, object frame */
    int64_t triangle_count;        /* 1 .. 2^31 - 1 */
    const uint32_t *indices;       /* triangle_count x 3, counter-clockwise = front */
    sunlit_attribute_mode normal_mode;
    const float *normals;          /* vertex_count x 3 or triangle_count x 9; need not be unit */
    sunlit_attribute_mode uv_mode;
    const float *uvs;              /* vertex_count x 2 or triangle_count x 6 */
    /* Per triangle, an index into the scene's material list (checked at
     * commit against the list's length); NULL = every triangle uses
     * `material`. */
    const uint32_t *material_indices;
    uint32_t material;             /* when material_indices is NULL */
    /* Named attributes the shading programs read (appended in 0.3): UV
     * maps besides the default one, their tangents, colour attributes
     * (copied). */
    int attribute_count;
    const sunlit_mesh_attribute *attributes;
    /* Texture space for generated coordinates (Blender's texspace
     * location and size, object frame): generated = (p - location) /
     * (2 size) + 1/2. size 0 0 0 = the mesh's bounding box (Blender's
     * auto texture space). */
    float texspace_location[3];
    float texspace_size[3];
} sunlit_mesh_params;

/* Defaults: everything 0 / NULL (no normals, no UVs, material 0). */
SUNLIT_API void sunlit_mesh_params_init(sunlit_mesh_params *params);

/* Add a mesh (copied) and return its id in *mesh_id. Degenerate triangles
 * (zero area) are kept but never hit; a NaN or Inf position, one past 1e18
 * scene units (Embree takes no box or ray beyond 1.844e18), an index
 * past vertex_count or a mode without its array is an error naming the
 * first offending vertex or triangle. */
SUNLIT_API sunlit_status sunlit_scene_add_mesh(sunlit_scene *scene,
                                               const sunlit_mesh_params *params,
                                               int *mesh_id);
/* Replace mesh `mesh_id`'s geometry (copied); its instances keep their
 * transforms and show the new geometry after the next commit. */
SUNLIT_API sunlit_status sunlit_scene_replace_mesh(sunlit_scene *scene, int mesh_id,
                                                   const sunlit_mesh_params *params);
/* Remove a mesh and every instance of it. */
SUNLIT_API sunlit_status sunlit_scene_remove_mesh(sunlit_scene *scene, int mesh_id);

/* Place mesh `mesh_id` in the world: object_to_world is a row-major 4x4
 * affine matrix (Blender's matrix_world; last row 0 0 0 1), finite and
 * invertible (|det| of its 3x3 part > 1e-12); mirrored transforms (det < 0)
 * are allowed. *instance_id receives the new instance's id.
 * sunlit_scene_commit refuses, naming the instance, one that takes its
 * mesh past 1e18 scene units in the world. */
SUNLIT_API sunlit_status sunlit_scene_add_instance(sunlit_scene *scene, int mesh_id,
                                                   const double object_to_world[16],
                                                   int *instance_id);
SUNLIT_API sunlit_status sunlit_scene_set_instance_transform(sunlit_scene *scene,
                                                             int instance_id,
                                                             const double object_to_world[16]);
SUNLIT_API sunlit_status sunlit_scene_remove_instance(sunlit_scene *scene, int instance_id);

/* Cycles' per-object Shadow Terminator settings (Blender: Object
 * properties > Shading > Shadow Terminator) for instance `instance_id`,
 * taking effect at the next sunlit_scene_commit (no BVH is rebuilt). A new
 * instance has both 0, which renders as before these settings existed;
 * Blender's defaults are 0.1 and 0, and the add-on always passes the
 * object's values. Both are dimensionless, 0 .. SUNLIT_TERMINATOR_OFFSET_MAX
 * (Blender 3.4 allows 0 .. 1, 5.0 any value >= 0 with 0 .. 1 in the UI).
 *   geometry_offset: the cut-off of the shadow-ray lift (Hanika, "Hacking
 *     the Shadow Terminator", Ray Tracing Gems II, 2021, ch. 4): a shadow
 *     ray from a smooth-shaded triangle (a mesh with normals) whose light
 *     lies within about this cosine of grazing the face or the shading
 *     normal starts on the smooth surface the vertex normals describe
 *     instead of the flat triangle, so the triangles next to it no longer
 *     cut a faceted shadow along the terminator. 0: off. Every shadow ray
 *     (parallel lights, the lighting map, lamps, emissive triangles); the
 *     rays that continue paths are not moved.
 *   shading_offset: s, pushing the terminator towards the light: the
 *     cosine of every reflected direction (the BSDF's value for light and
 *     sampled rays alike) at angle theta from the shading normal is
 *     replaced by cos(theta / (1 - s / 2)), 0 past that angle's 90
 *     degrees; 0: off; 1 darkens to black at 45 degrees; 2 and above: off
 *     (Cycles' multiplier is then negative or infinite).
 * docs/rendering.md, "Where shadow rays start". */
#define SUNLIT_TERMINATOR_OFFSET_MAX 1e6
SUNLIT_API sunlit_status sunlit_scene_set_instance_shadow_terminator(sunlit_scene *scene,
                                                                     int instance_id,
                                                                     double geometry_offset,
                                                                     double shading_offset);

/* Append a material to the scene's list (retained) and return its index
 * in *index; triangles refer to it by that index. */
SUNLIT_API sunlit_status sunlit_scene_add_material(sunlit_scene *scene,
                                                   sunlit_material *material, int *index);
/* Replace the material at `index` (the old one is released). */
SUNLIT_API sunlit_status sunlit_scene_set_material(sunlit_scene *scene, int index,
                                                   sunlit_material *material);

/* The environment that lights the scene and that camera rays see where
 * they miss (retained; NULL = black, no parallel lights). */
SUNLIT_API sunlit_status sunlit_scene_set_environment(sunlit_scene *scene,
                                                      sunlit_environment *environment);

/* Blender's lamp kinds, as its render engine hands them over. */
typedef enum sunlit_lamp_type {
    /* A sphere of `radius` (0 = a point) emitting uniformly: Blender's
     * point lamp. */
    SUNLIT_LAMP_POINT = 0,
    /* A point lamp restricted to a cone about the lamp's -Z axis of
     * half-angle spot_size_deg / 2, with Blender's smoothstep blend. */
    SUNLIT_LAMP_SPOT = 1,
    /* A rectangle size_x x size_y in the lamp's XY plane, emitting
     * towards its -Z side (Blender's area lamp, shape rectangle / square). */
    SUNLIT_LAMP_AREA_RECTANGLE = 2,
    /* A disk (ellipse) of diameters size_x, size_y in the lamp's XY plane,
     * emitting towards -Z. */
    SUNLIT_LAMP_AREA_DISK = 3,
    /* A distant light from the lamp's +Z axis (it shines along -Z) with an
     * angular diameter angle_deg (0 = a delta): Blender's sun lamp. */
    SUNLIT_LAMP_SUN = 4
} sunlit_lamp_type;

typedef struct sunlit_lamp_params {
    size_t size;               /* set by sunlit_lamp_params_init */
    sunlit_lamp_type type;
    double lamp_to_world[16];  /* row-major 4x4 (Blender's matrix_world); rigid + uniform scale */
    /* Emission = color_rgb x power, with Blender's conventions (Cycles):
     * POINT and SPOT: radiant intensity power / (4 pi) per steradian (a
     * spot is a point lamp masked by its cone, not renormalised), spread
     * over the sphere of `radius` as uniform radiance; AREA: a one-sided
     * Lambertian emitter of radiance power / (4 x area) (Cycles' area.h:
     * Blender's area "power" is not the flux, which is pi/4 x power);
     * SUN: irradiance `power` at normal incidence, uniform radiance inside
     * its cone. Units: the environment's radiance units x m^2 x sr
     * (POINT, SPOT, AREA; "W" in Blender) and radiance units x sr (SUN).
     * Each color_rgb[k] x power is at most 1e30 (the integrator carries
     * radiance in float). */
    double color_rgb[3];
    double power;
    double radius;             /* POINT, SPOT: sphere radius (Blender's shadow_soft_size); 0 = point */
    double spot_size_deg;      /* SPOT: full cone angle, (0, 180] */
    double spot_blend;         /* SPOT: [0, 1] */
    double size_x, size_y;     /* AREA: extents in the lamp's X and Y, > 0 */
    double angle_deg;          /* SUN: angular diameter, [0, 180) */
    int visible_to_camera;     /* 1: camera rays see the lamp's surface (AREA, POINT with radius) */
} sunlit_lamp_params;

/* Defaults: POINT at the origin, white, power 0, radius 0, spot 45 deg,
 * blend 0.15, size 1 x 1, angle 0.526 deg (the sun's mean angular
 * diameter), visible_to_camera 0. */
SUNLIT_API void sunlit_lamp_params_init(sunlit_lamp_params *params);
SUNLIT_API sunlit_status sunlit_scene_add_lamp(sunlit_scene *scene,
                                               const sunlit_lamp_params *params, int *lamp_id);
SUNLIT_API sunlit_status sunlit_scene_set_lamp(sunlit_scene *scene, int lamp_id,
                                               const sunlit_lamp_params *params);
SUNLIT_API sunlit_status sunlit_scene_remove_lamp(sunlit_scene *scene, int lamp_id);

/* Build what changed since the last commit: Embree BVHs of added or
 * replaced meshes, the top level, the emissive-triangle and lamp
 * distributions. Checks every triangle's material index against the
 * material list (an error naming the mesh, and the triangle when the mesh
 * has per-triangle indices). Refused while a render of the scene runs.
 * Runs on the device's threads. A scene that was never committed cannot be
 * rendered. */
SUNLIT_API sunlit_status sunlit_scene_commit(sunlit_scene *scene);

/* What a committed scene holds and what it costs (plain data; start with
 * sunlit_scene_info_init). */
typedef struct sunlit_scene_info {
    size_t size;                  /* set by sunlit_scene_info_init */
    int mesh_count;
    int instance_count;
    int material_count;
    int lamp_count;
    int64_t triangle_count;       /* over meshes (each once) */
    int64_t instanced_triangle_count; /* over instances */
    int64_t emissive_triangle_count;  /* over instances, for next-event estimation */
    /* Bytes the scene holds besides Embree's BVHs: mesh arrays
     * (positions, indices, per-vertex normals, material ids), per-corner
     * normals and UVs on their own, per-instance data, and the light
     * distributions. */
    size_t mesh_bytes;
    size_t corner_attribute_bytes;
    size_t instance_bytes;
    size_t light_bytes;
    /* Embree's own memory for the BVHs (its memory monitor). */
    size_t embree_bytes;
    double bounds_min[3], bounds_max[3]; /* world bounding box of the instances */
    int committed;                /* 1 when nothing changed since the last commit */
} sunlit_scene_info;

SUNLIT_API void sunlit_scene_info_init(sunlit_scene_info *info);
SUNLIT_API sunlit_status sunlit_scene_get_info(const sunlit_scene *scene, sunlit_scene_info *info);

/* ---- camera and render (module render) ----------------------------------- */

typedef enum sunlit_camera_type {
    SUNLIT_CAMERA_PERSPECTIVE = 0,
    SUNLIT_CAMERA_ORTHOGRAPHIC = 1
} sunlit_camera_type;

/* Blender's sensor fit. */
typedef enum sunlit_sensor_fit {
    SUNLIT_SENSOR_FIT_AUTO = 0,       /* sensor_width spans the larger image side */
    SUNLIT_SENSOR_FIT_HORIZONTAL = 1, /* sensor_width spans the width */
    SUNLIT_SENSOR_FIT_VERTICAL = 2    /* sensor_height spans the height */
} sunlit_sensor_fit;

/* A camera in Blender's convention: it looks down its local -Z with +Y up
 * (+X to the right); camera_to_world is the camera object's matrix_world
 * (row-major 4x4, rigid). */
typedef struct sunlit_camera_params {
    size_t size;                  /* set by sunlit_camera_params_init */
    sunlit_camera_type type;
    double camera_to_world[16];
    double focal_length_mm;       /* PERSPECTIVE, > 0 */
    double sensor_width_mm;       /* > 0 */
    double sensor_height_mm;      /* > 0 (SENSOR_FIT_VERTICAL) */
    sunlit_sensor_fit sensor_fit;
    double shift_x, shift_y;      /* in units of the larger side, as Blender's */
    double ortho_scale;           /* ORTHOGRAPHIC: the larger side's extent, scene units */
    double clip_start, clip_end;  /* scene units along the view direction, 0 <= start < end */
    /* Thin-lens depth of field: the aperture's f-number (0 = a pinhole,
     * no defocus) and the distance in focus (scene units, > 0). The lens
     * radius is focal_length / (2 f-number) (Blender's aperture_fstop). */
    double aperture_fstop;
    double focus_distance;
} sunlit_camera_params;

/* Every camera ray must start and point where Embree takes rays (each
 * coordinate within 1e18): sunlit_render_create refuses, naming the
 * fields, a camera position, an orthographic plane (ortho_scale, shift),
 * a lens radius, a focus distance or a clip_start past 1e18 scene units,
 * and a perspective view plane (sensor / focal length, shift) reaching past
 * 1e6 at unit distance (a field of view of about 180 deg). */
/* Defaults: PERSPECTIVE at the origin looking down -Z, 50 mm on a 36 x 24
 * mm sensor, AUTO fit, no shift, ortho_scale 6, clip 0.1 .. 1000, no
 * depth of field (fstop 0, focus 10). */
SUNLIT_API void sunlit_camera_params_init(sunlit_camera_params *params);

typedef struct sunlit_render sunlit_render;

/* Where a render's random numbers come from (docs/rendering.md, "Sampler").
 * INDEPENDENT: independent uniform numbers per (pixel, sample, seed)
 * (PCG32), whose sample variance is an honest estimate of the error. SOBOL:
 * an Owen-scrambled Sobol sequence, padded in pairs of dimensions (Burley,
 * "Practical Hash-based Owen Scrambling", JCGT 2020), as two independently
 * scrambled replicates interleaved (even and odd samples): the error falls
 * faster with the samples, and the spread of the two replicates' means
 * gives the progress's error estimate. The variance pass and
 * noise_threshold use the samples' variance with either sampler, which
 * with SOBOL overstates the error (conservative: pixels stop later than
 * they could, never earlier). Both are deterministic per (pixel of the
 * full image, sample, seed). The values are pinned. */
typedef enum sunlit_sampler {
    SUNLIT_SAMPLER_INDEPENDENT = 0,
    SUNLIT_SAMPLER_SOBOL = 1
} sunlit_sampler;

typedef struct sunlit_render_params {
    size_t size;                  /* set by sunlit_render_params_init */
    int width, height;            /* the full image, pixels, 1 .. 65536 each */
    /* The sub-rectangle rendered (border render), in pixels of the full
     * image, top-left origin; width or height 0 = the whole image. Its
     * pixels are bit for bit those of the full render. */
    int border_x, border_y, border_width, border_height;
    int samples;                  /* samples per pixel, >= 1 (the most, with noise_threshold) */
    /* Adaptive stop (0 = off): a pixel stops when its estimated standard
     * error / max(its value, noise_floor) falls below it, checked after
     * every pass from min_samples on. noise_floor is 1e-3 x the image's
     * mean luminance after the first pass (noise_reference > 0 gives it
     * instead: a farm passes the same to every tile so their pixels stop
     * alike). */
    double noise_threshold;
    double noise_reference;
    int min_samples;              /* >= 1; the adaptive stop's first check */
    double time_limit_s;          /* wall time, 0 = none: stops after the pass that passes it */
    int max_bounces;              /* 0 = direct light only, ..1024 */
    int rr_start_bounce;          /* Russian roulette from this bounce on */
    int tile_size;                /* pixels per tile side (scheduling only), 8..1024 */
    uint64_t seed;
    /* The pixel filter's width in pixels (Blackman-Harris, importance
     * sampled, as Cycles: each sample counts only in its own pixel, which
     * keeps pixels independent); 0.01 samples pixel centres only. */
    double filter_width_px;
    int samples_per_pass;         /* samples each pixel gets per pass, >= 1 */
    int sampler;                  /* a sunlit_sampler */
} sunlit_render_params;

/* Defaults: 640 x 360, whole image, 64 samples, noise threshold 0
 * (reference 0, min samples 16), no time limit, 8 bounces, Russian
 * roulette from bounce 3, 32-pixel tiles, seed 0, filter 1.5 px, 1 sample
 * per pass, the Sobol sampler. */
SUNLIT_API void sunlit_render_params_init(sunlit_render_params *params);

/* A render of `scene` (committed) through `camera`: allocates the film
 * for the sub-rectangle and validates everything (a message naming the
 * field), but traces nothing until sunlit_render_start. The scene and its
 * device must outlive the render and not change while it runs. */
SUNLIT_API sunlit_status sunlit_render_create(sunlit_scene *scene,
                                              const sunlit_camera_params *camera,
                                              const sunlit_render_params *params,
                                              sunlit_render **out);
/* Cancel (if running), wait and free. NULL is a no-op. */
SUNLIT_API void sunlit_render_destroy(sunlit_render *render);

/* Start rendering on a thread of its own, which runs passes on the
 * device's pool, and return at once. A render starts once. */
SUNLIT_API sunlit_status sunlit_render_start(sunlit_render *render);
/* Ask a running render to stop; returns at once (wait for it to end).
 * Any thread; a render not running is a no-op. */
SUNLIT_API sunlit_status sunlit_render_cancel(sunlit_render *render);
/* Block until the render ends and return its status: SUNLIT_OK when it
 * finished, SUNLIT_ERROR_CANCELLED when it was cancelled (its film keeps
 * the passes completed), the worker's error otherwise (also recorded on
 * the device). A render never started returns SUNLIT_ERROR_INVALID_ARGUMENT.
 * Poll sunlit_render_get_progress to wait with a timeout; waiting twice
 * returns the same status. */
SUNLIT_API sunlit_status sunlit_render_wait(sunlit_render *render);
/* start + wait: a render in the caller's thread's time. */
SUNLIT_API sunlit_status sunlit_render_run(sunlit_render *render);

typedef enum sunlit_render_state {
    SUNLIT_RENDER_CREATED = 0,
    SUNLIT_RENDER_RUNNING = 1,
    SUNLIT_RENDER_FINISHED = 2,
    SUNLIT_RENDER_CANCELLED = 3,
    SUNLIT_RENDER_FAILED = 4
} sunlit_render_state;

/* Progress, readable at any time from any thread (plain data; start with
 * sunlit_render_progress_init). */
typedef struct sunlit_render_progress {
    size_t size;                  /* set by sunlit_render_progress_init */
    sunlit_render_state state;
    int passes_done;              /* passes whose every pixel is on the film */
    int samples_done;             /* samples of the pixels still sampling, after passes_done */
    double fraction_done;         /* 0..1: samples taken over the most to take */
    double elapsed_s;
    /* The film's estimated error after passes_done: per-pixel standard
     * error / max(value, noise floor), pooled over each pixel's 5 x 5
     * neighbourhood, mean and 95th percentile over the rendered pixels
     * (-1 until every pixel has 2 samples). From the samples' variance
     * with INDEPENDENT, from the two replicates with SOBOL: within 1.5x of
     * the measured error with either (docs/rendering.md, "The error
     * estimate"). */
    double relative_error_mean;
    double relative_error_p95;
    int64_t pixels_converged;     /* stopped by the noise threshold */
    int64_t pixels;               /* in the sub-rectangle */
} sunlit_render_progress;

SUNLIT_API void sunlit_render_progress_init(sunlit_render_progress *progress);
SUNLIT_API sunlit_status sunlit_render_get_progress(const sunlit_render *render,
                                                    sunlit_render_progress *progress);

/* The film's passes. Every value is finite: a mean or a variance past
 * FLT_MAX (a variance does from sample values of 1.8e19 on) reads as
 * FLT_MAX, "at least this much". */
typedef enum sunlit_pass {
    /* Linear RGB radiance in the environment's units (nits when the map
     * is calibrated), and alpha = the fraction of samples that hit
     * geometry (4 channels). */
    SUNLIT_PASS_COMBINED = 0,
    /* The first non-delta surface's albedo (denoising albedo), 3 channels. */
    SUNLIT_PASS_ALBEDO = 1,
    /* Its shading normal, world frame, 3 channels. */
    SUNLIT_PASS_NORMAL = 2,
    /* The variance of the combined pass's mean per channel (its squared
     * standard error) from the samples' variance, s^2 / n, 3 channels:
     * unbiased with the independent sampler, an overstatement with Sobol
     * (see sunlit_sampler). */
    SUNLIT_PASS_VARIANCE = 3,
    /* Samples taken per pixel, 1 channel. */
    SUNLIT_PASS_SAMPLE_COUNT = 4
} sunlit_pass;

/* Copy a pass of the sub-rectangle into a caller buffer of `channels`
 * floats per pixel (1..4: fewer than the pass has drops the last ones,
 * more pads with 0, and alpha with 1), rows `row_stride_bytes` apart (0 =
 * packed), bottom row first when flip_vertical (Blender's order). Consistent
 * at pass granularity: while the render runs it reads the last completed
 * pass. Thread-safe against the running render. */
SUNLIT_API sunlit_status sunlit_render_read_pass(const sunlit_render *render, sunlit_pass pass,
                                                 float *buffer, int channels,
                                                 size_t row_stride_bytes, int flip_vertical);
/* Write a pass as an OpenEXR (float, its channels) of the sub-rectangle,
 * atomically (a temporary file renamed). */
SUNLIT_API sunlit_status sunlit_render_write_exr(const sunlit_render *render, sunlit_pass pass,
                                                 const char *path);

#define SUNLIT_RENDER_MAX_DEPTHS 33 /* bounce depths reported: 0..31, then 32 and more */

/* Where the image's energy came from (plain data; start with
 * sunlit_render_stats_init). "Energy" is the sum over the film of the
 * luminance the samples carried. */
typedef struct sunlit_render_stats {
    size_t size;                  /* set by sunlit_render_stats_init */
    /* By the bounce at which light was picked up: [0] what camera rays
     * see directly (emitters, the background), [1] direct light on the
     * first surface, [k] light after k - 1 further scatterings. */
    double energy_by_depth[SUNLIT_RENDER_MAX_DEPTHS];
    /* By source kind. */
    double energy_background;     /* camera rays (and delta paths) that see the panorama */
    double energy_environment;    /* the panorama lighting surfaces */
    double energy_parallel;       /* parallel lights: the environment's and sun lamps */
    double energy_lamps;          /* point, spot and area lamps */
    double energy_emission;       /* emissive triangles */
    double energy_total;
    /* The smallest max_bounces that keeps 99.5% of the energy this render
     * saw (meaningful when it ran with a larger max_bounces). */
    int recommended_max_bounces;
    int64_t camera_rays, intersection_rays, occlusion_rays;
    double elapsed_s;
    double rays_per_second;       /* (intersection + occlusion) / elapsed */
    size_t film_bytes;
    /* Light terms the integrator left out because they were not finite in
     * its float arithmetic (past FLT_MAX = 3.4e38, or NaN): a lamp of
     * power 1e30 seen from 1e-5 scene units, a map pixel near FLT_MAX
     * times a large strength. Each term is one light reached by one
     * strategy at one path vertex; a path whose finite terms sum past
     * FLT_MAX loses all of them. Such light renders black, not saturated,
     * so a render with a count above 0 is darker than its scene: scale the
     * emitters or the strength down. Also counted, one each: paths ended
     * by a ray Embree cannot take (a coordinate past 1.844e18; the scene
     * and camera limits keep every ray inside it, so this is a last guard).
     * 0 for every scene within the ordinary ranges. Of the complete passes, like the energies, so the
     * same for any thread count. */
    int64_t dropped_contributions;
} sunlit_render_stats;

SUNLIT_API void sunlit_render_stats_init(sunlit_render_stats *stats);
SUNLIT_API sunlit_status sunlit_render_get_stats(const sunlit_render *render,
                                                 sunlit_render_stats *stats);

#ifdef __cplusplus

}
#endif

#endif /* SUNLIT_H */
