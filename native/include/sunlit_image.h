/*
 * sunlit_image.h — images (module image): the linear float RGB maps every
 * other module reads, and the equirectangular mapping between pixels and
 * directions.
 *
 * An image is loaded from a file (OpenImageIO: OpenEXR, Radiance HDR, and
 * 8-bit files decoded to linear), made from the caller's pixels, or made by
 * the library (a residual, a rendered sky); it remembers its file's windows
 * and how its absolute scale (nits_per_unit, cd/m^2 per unit of luminance)
 * was decided.
 *
 * Ownership: sunlit_image is reference counted (sunlit_core.h). Caller
 * buffers are copied in and out; a pixel pointer the library returns is
 * borrowed for as long as the image lives.
 *
 * Units: pixels are linear Rec.709 RGB; u, v in [0, 1] over the image with
 * v = 0 the top row (the zenith); directions are unit vectors of the world
 * frame (Z up, +X at the image centre); solid angles in steradians.
 */
#ifndef SUNLIT_IMAGE_H
#define SUNLIT_IMAGE_H

#include "sunlit_core.h"

#ifdef __cplusplus
extern "C" {
#endif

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

/* Reference counting, for owners that share an image. An image starts
 * with one reference, its creator's. sunlit_image_retain adds one;
 * sunlit_image_release (and sunlit_image_destroy, the same call) drops one
 * and frees the image when the count reaches 0. The library keeps no image
 * beyond a call (sunlit_environment_create copies its map, which may be
 * destroyed right after). The counts are C11
 * atomics, so retain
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

#ifdef __cplusplus
}
#endif

#endif /* SUNLIT_IMAGE_H */
