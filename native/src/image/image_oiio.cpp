/*
 * image_oiio.cpp — image file I/O through OpenImageIO, the library's only
 * C++. Every entry point has C linkage and catches every exception: nothing
 * C++ crosses into the C side.
 */
#include "image.h"
#include "oiio_message.hpp"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <pthread.h>
#include <strings.h>
#include <sys/stat.h>

namespace {

using OIIO::ImageInput;
using OIIO::ImageOutput;
using OIIO::ImageSpec;
using OIIO::TypeDesc;

/* Radiance's luminous efficacy of its RGB "watts": luminance in cd/m^2 =
 * 179 * (0.265 R + 0.670 G + 0.065 B) (Ward, Radiance manual, "pvalue"). */
constexpr double kRadianceEfficacy = 179.0;

using sunlit_oiio::one_line;

/* IEC 61966-2-1 (sRGB) electro-optical transfer function: the encoded value
 * v in [0, 1] to linear light. */
inline float srgb_to_linear(float v)
{
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

/* How the file's values are encoded: 0 linear, else the EOTF to apply. */
enum class encoding { linear, srgb, gamma };

/* OpenImageIO names the colour space in oiio:ColorSpace: "sRGB" for PNG and
 * JPEG without other information, "GammaCorrectedX" (with oiio:Gamma) for a
 * PNG gAMA chunk, "Linear"/"linear" for float formats. An 8-bit file that
 * says nothing is display-referred by convention (sRGB). */
encoding file_encoding(const ImageSpec &spec, float *gamma)
{
    std::string space = spec.get_string_attribute("oiio:ColorSpace");
    std::string lower;
    for (char c : space)
        lower += char(std::tolower(static_cast<unsigned char>(c)));
    if (lower.find("srgb") != std::string::npos)
        return encoding::srgb;
    if (lower.rfind("gammacorrected", 0) == 0) {
        *gamma = spec.get_float_attribute("oiio:Gamma", 0.0f);
        if (!(std::isfinite(*gamma) && *gamma > 0.0f))
            *gamma = float(std::atof(lower.c_str() + 14));
        if (std::isfinite(*gamma) && *gamma > 0.0f && *gamma != 1.0f)
            return encoding::gamma;
        return encoding::linear;
    }
    bool eight_bit = spec.format.basetype == TypeDesc::UINT8 ||
                     spec.format.basetype == TypeDesc::INT8;
    if (eight_bit && lower.find("linear") == std::string::npos)
        return encoding::srgb;
    return encoding::linear;
}

/* Decode display-encoded values of n floats in place. */
void decode_to_linear(float *values, size_t n, encoding how, float gamma)
{
    if (how == encoding::srgb) {
        for (size_t i = 0; i < n; ++i)
            values[i] = srgb_to_linear(values[i]);
    } else if (how == encoding::gamma) {
        for (size_t i = 0; i < n; ++i)
            values[i] = values[i] > 0.0f ? std::pow(values[i], gamma) : values[i];
    }
}

/* Grey (1 or 2 channels: Y or Y + alpha) read into channel 0 of each RGB
 * triple is replicated into the other two. */
void replicate_grey(float *rgb, size_t pixels)
{
    for (size_t i = 0; i < pixels; ++i)
        rgb[3 * i + 1] = rgb[3 * i + 2] = rgb[3 * i];
}

std::string read_error(ImageInput &input)
{
    std::string why = one_line(input.geterror());
    return why.empty() ? std::string("read failed") : why;
}

/* Rows per strip for a file `width` pixels wide: about 24 MiB of RGB
 * float. For maps up to 8192 wide that is a multiple of 256 rows, a
 * multiple of every OpenEXR compression's block of lines (1, 16, 32, 256),
 * so no block is decoded twice; wider maps take multiples of 16 rows (only
 * a DWAB block of 256 lines is then decoded more than once). */
int strip_rows(const ImageSpec &spec)
{
    const size_t row_bytes = size_t(spec.width) * 3 * sizeof(float);
    size_t rows = (size_t(24) << 20) / row_bytes;
    rows = rows >= 256 ? rows / 256 * 256 : std::max<size_t>(16, rows / 16 * 16);
    if (spec.tile_height > 0)
        rows = std::max(size_t(spec.tile_height),
                        rows / size_t(spec.tile_height) * size_t(spec.tile_height));
    return int(rows);
}

/* Measuring one strip for the image's statistics (image/stats.c), on a
 * thread of its own while the next strip is read. */
struct strip_measure {
    sunlit__image_stats *stats;
    const float *rgb;
    int top, bottom;
    pthread_t thread;
    bool running;
};

void *measure_strip(void *argument)
{
    strip_measure *m = static_cast<strip_measure *>(argument);
    sunlit__image_stats_add_rows(m->stats, m->rgb, m->top, m->bottom);
    return nullptr;
}

/* Wait for the strip being measured, if any: strips are measured one at a
 * time and in row order, so the sums are the same as in one pass. */
void finish_measure(strip_measure &m)
{
    if (m.running)
        pthread_join(m.thread, nullptr);
    m.running = false;
}

/* Joins on every way out of the reading loop, exceptions included. */
struct measure_guard {
    strip_measure &m;
    ~measure_guard() { finish_measure(m); }
};

/* The data window, which is the display window, read into the image. Each
 * strip is finished (grey replicated, decoded to linear), then measured
 * for the image's statistics on a second thread while OpenImageIO decodes
 * the next one: the measuring pass (about 8 ns a pixel, bound by its
 * arithmetic, not by memory) then costs no wall time when a core is free.
 * `stats`
 * may be NULL (no memory for them: the image is then measured by each
 * call). */
sunlit_status read_into_image(const char *path, ImageInput &input, const ImageSpec &spec,
                              int read_channels, encoding how, float gamma,
                              sunlit__image_stats *stats, sunlit_image *image)
{
    const OIIO::stride_t xstride = 3 * sizeof(float);
    const OIIO::stride_t ystride = xstride * spec.width;
    const bool tiled = spec.tile_width > 0 && spec.tile_height > 0;
    const int rows = strip_rows(spec);
    strip_measure measure = {stats, image->rgb, 0, 0, pthread_t(), false};
    measure_guard guard{measure};
    for (int top = 0; top < spec.height; top += rows) {
        int bottom = std::min(spec.height, top + rows);
        float *d = image->rgb + size_t(top) * size_t(spec.width) * 3;
        /* OpenImageIO 2.4's read_scanlines divides by zero on tiled files. */
        bool ok = tiled ? input.read_tiles(0, 0, spec.x, spec.x + spec.width, spec.y + top,
                                           spec.y + bottom, 0, 1, 0, read_channels,
                                           TypeDesc::FLOAT, d, xstride, ystride)
                        : input.read_scanlines(0, 0, spec.y + top, spec.y + bottom, 0, 0,
                                               read_channels, TypeDesc::FLOAT, d, xstride,
                                               ystride);
        finish_measure(measure);
        if (!ok)
            return sunlit__fail(SUNLIT_ERROR_FORMAT, "%s: truncated or damaged pixel data (%s)",
                                path, read_error(input).c_str());
        const size_t strip_pixels = size_t(bottom - top) * size_t(spec.width);
        if (read_channels == 1)
            replicate_grey(d, strip_pixels);
        decode_to_linear(d, strip_pixels * 3, how, gamma);
        if (!stats)
            continue;
        measure.top = top;
        measure.bottom = bottom;
        measure.running = pthread_create(&measure.thread, nullptr, measure_strip, &measure) == 0;
        if (!measure.running) /* no thread to be had: measure it here */
            sunlit__image_stats_add_rows(stats, image->rgb, top, bottom);
    }
    finish_measure(measure);
    return SUNLIT_OK;
}

/* Read rows [y0, y1) of the data window (file coordinates) through a strip
 * buffer, copying the part inside the display window into the image. Used
 * when the two windows differ; costs at most one strip of memory. */
sunlit_status read_through_strips(const char *path, ImageInput &input, const ImageSpec &spec,
                                  int read_channels, int x0, int x1, int y0, int y1,
                                  sunlit_image *image)
{
    const size_t row_floats = size_t(spec.width) * size_t(read_channels);
    const size_t strip_bytes = size_t(16) << 20;
    int rows = int(std::max<size_t>(1, strip_bytes / (row_floats * sizeof(float))));
    /* Tiled files read fastest by whole rows of tiles (OpenImageIO reads the
     * tiles a strip touches either way). */
    if (spec.tile_height > 0)
        rows = std::max(spec.tile_height, rows / spec.tile_height * spec.tile_height);
    std::vector<float> strip(row_floats * size_t(rows));
    const bool tiled = spec.tile_width > 0 && spec.tile_height > 0;
    /* Tiles are read whole: a tiled strip starts on a tile row and may end
     * at the data window's bottom edge. (OpenImageIO 2.4's read_scanlines
     * divides by zero on tiled files.) */
    int first = tiled ? spec.y + (y0 - spec.y) / spec.tile_height * spec.tile_height : y0;
    for (int top = first; top < y1;) {
        int bottom = std::min(top + rows, tiled ? spec.y + spec.height : y1);
        bool ok = tiled ? input.read_tiles(0, 0, spec.x, spec.x + spec.width, top, bottom, 0, 1,
                                           0, read_channels, TypeDesc::FLOAT, strip.data())
                        : input.read_scanlines(0, 0, top, bottom, 0, 0, read_channels,
                                               TypeDesc::FLOAT, strip.data());
        if (!ok) {
            return sunlit__fail(SUNLIT_ERROR_FORMAT, "%s: truncated or damaged pixel data (%s)",
                                path, read_error(input).c_str());
        }
        for (int y = std::max(top, y0); y < std::min(bottom, y1); ++y) {
            const float *s = strip.data() + size_t(y - top) * row_floats +
                             size_t(x0 - spec.x) * size_t(read_channels);
            float *d = image->rgb + (size_t(y - spec.full_y) * size_t(image->width) +
                                     size_t(x0 - spec.full_x)) * 3;
            for (int x = x0; x < x1; ++x, s += read_channels, d += 3) {
                d[0] = s[0];
                d[1] = read_channels > 1 ? s[1] : s[0];
                d[2] = read_channels > 2 ? s[2] : s[0];
            }
        }
        top = bottom;
    }
    return SUNLIT_OK;
}

sunlit_status load(const char *path, sunlit_image **out)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return sunlit__fail(SUNLIT_ERROR_IO, "%s: cannot open: %s", path, std::strerror(errno));
    if (S_ISDIR(st.st_mode))
        return sunlit__fail(SUNLIT_ERROR_IO, "%s: is a folder, not an image", path);
    /* A FIFO, socket or device has no size to check and may block or never
     * end (a FIFO with no writer, /dev/zero): only regular files are maps. */
    if (!S_ISREG(st.st_mode))
        return sunlit__fail(SUNLIT_ERROR_IO,
                            "%s: not a regular file (a device, FIFO or socket), not an image",
                            path);
    if (st.st_size == 0)
        return sunlit__fail(SUNLIT_ERROR_FORMAT, "%s: the file is empty (0 bytes)", path);

    std::unique_ptr<ImageInput> input = ImageInput::open(path);
    if (!input) {
        std::string why = one_line(OIIO::geterror());
        return sunlit__fail(SUNLIT_ERROR_FORMAT, "%s: not an image OpenImageIO can read (%s)",
                            path, why.empty() ? "unknown format" : why.c_str());
    }
    ImageSpec spec = input->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) {
        return sunlit__fail(SUNLIT_ERROR_FORMAT, "%s: image of %d x %d pixels, %d channels", path,
                            spec.width, spec.height, spec.nchannels);
    }
    if (spec.depth > 1)
        return sunlit__fail(SUNLIT_ERROR_UNSUPPORTED, "%s: volume images (depth %d) are not maps",
                            path, spec.depth);
    /* The display window is the picture (OpenEXR: displayWindow; formats
     * without one report it equal to the data window). */
    if (spec.full_width <= 0 || spec.full_height <= 0) {
        spec.full_x = spec.x;
        spec.full_y = spec.y;
        spec.full_width = spec.width;
        spec.full_height = spec.height;
    }
    /* The header's sizes are the file's claim, checked before anything is
     * allocated: a few hundred bytes may claim 1e10 pixels (the display
     * window alone sets the allocation, and is filled black where the data
     * do not cover it). */
    const int64_t display_pixels = int64_t(spec.full_width) * int64_t(spec.full_height);
    const int64_t data_pixels = int64_t(spec.width) * int64_t(spec.height);
    if (display_pixels > SUNLIT_IMAGE_MAX_PIXELS || data_pixels > SUNLIT_IMAGE_MAX_PIXELS) {
        const bool display = display_pixels > SUNLIT_IMAGE_MAX_PIXELS;
        return sunlit__fail(SUNLIT_ERROR_UNSUPPORTED,
                            "%s: the file's %s window of %d x %d pixels is larger than the "
                            "%lld pixels (32768 x 16384) a map may have",
                            path, display ? "display" : "data",
                            display ? spec.full_width : spec.width,
                            display ? spec.full_height : spec.height,
                            (long long)SUNLIT_IMAGE_MAX_PIXELS);
    }
    /* Grey maps (Y, or Y and alpha) are replicated; of 3 channels or more,
     * the first three are R, G, B (OpenImageIO orders R, G, B, A first). */
    const int read_channels = spec.nchannels >= 3 ? 3 : 1;

    sunlit_image *image = nullptr;
    sunlit_status status = sunlit__image_new(spec.full_width, spec.full_height, &image);
    if (status != SUNLIT_OK)
        return status;
    sunlit_image_file_info &info = image->file;
    info.display_x = spec.full_x;
    info.display_y = spec.full_y;
    info.data_x = spec.x;
    info.data_y = spec.y;
    info.data_width = spec.width;
    info.data_height = spec.height;
    info.bits_per_channel = int(spec.format.size() * 8);

    /* Integer pixels are display-referred unless the file says linear;
     * float pixels (OpenEXR, Radiance, float TIFF, PFM) are scene-linear by
     * the formats' conventions, and decoding a mislabelled HDR sun with
     * the EOTF would raise it to the power 2.4, so they never are. */
    float gamma = 1.0f;
    bool integer = !(spec.format.basetype == TypeDesc::FLOAT ||
                     spec.format.basetype == TypeDesc::HALF ||
                     spec.format.basetype == TypeDesc::DOUBLE);
    encoding how = integer ? file_encoding(spec, &gamma) : encoding::linear;
    bool eight_bit = integer && spec.format.size() == 1;

    /* Without memory for the statistics the image is still read (only not
     * cached: each call then measures it). */
    sunlit__image_stats stats;
    bool measured = sunlit__image_stats_begin(&stats, image->width, image->height) == SUNLIT_OK;

    const size_t pixels = size_t(image->width) * size_t(image->height);
    const bool same_window = spec.x == spec.full_x && spec.y == spec.full_y &&
                             spec.width == spec.full_width && spec.height == spec.full_height;
    if (same_window) {
        /* Straight into the image, a strip of rows at a time: no scratch
         * copy of the map, and OpenImageIO's own decoding buffers stay the
         * size of one strip rather than of the whole file. */
        status = read_into_image(path, *input, spec, read_channels, how, gamma,
                                 measured ? &stats : nullptr, image);
        if (status != SUNLIT_OK) {
            sunlit__image_stats_release(&stats);
            sunlit_image_destroy(image);
            return status;
        }
    } else {
        /* Black where the data window does not reach; the part of it
         * inside the display window is read through strips. */
        std::memset(image->rgb, 0, pixels * 3 * sizeof(float));
        int x0 = std::max(spec.x, spec.full_x);
        int x1 = std::min(spec.x + spec.width, spec.full_x + spec.full_width);
        int y0 = std::max(spec.y, spec.full_y);
        int y1 = std::min(spec.y + spec.height, spec.full_y + spec.full_height);
        int64_t covered = 0;
        if (x0 < x1 && y0 < y1) {
            covered = int64_t(x1 - x0) * int64_t(y1 - y0);
            status = read_through_strips(path, *input, spec, read_channels, x0, x1, y0, y1, image);
            if (status != SUNLIT_OK) {
                sunlit__image_stats_release(&stats);
                sunlit_image_destroy(image);
                return status;
            }
        }
        info.partial_data_window = 1;
        info.uncovered_pixels = int64_t(pixels) - covered;
        info.dropped_pixels = int64_t(spec.width) * int64_t(spec.height) - covered;
        /* A rare case: finished and measured in passes of its own. */
        decode_to_linear(image->rgb, pixels * 3, how, gamma);
        if (measured)
            sunlit__image_stats_add_rows(&stats, image->rgb, 0, image->height);
    }
    if (measured)
        sunlit__image_stats_adopt(image, &stats);
    info.decoded_to_linear = how != encoding::linear;
    info.low_dynamic_range = how != encoding::linear || eight_bit;

    float white = spec.get_float_attribute("whiteLuminance", 0.0f);
    if (std::isfinite(white) && white > 0.0f) {
        image->nits_per_unit = white;
        image->nits_source = SUNLIT_NITS_FILE;
    } else if (!std::strcmp(input->format_name(), "hdr")) {
        /* Radiance pixels are radiance in W/(sr m^2) multiplied by EXPOSURE,
         * which is 1 when the header has no EXPOSURE line (the Radiance file
         * format), so one unit is 179 / EXPOSURE cd/m^2 (Radiance's 179 lm/W
         * efficacy): with or without the line, EXPOSURE=1 is one picture. */
        float exposure = spec.get_float_attribute("hdr:exposure", 1.0f);
        if (!(std::isfinite(exposure) && exposure > 0.0f))
            exposure = 1.0f;
        image->nits_per_unit = kRadianceEfficacy / exposure;
        image->nits_source = SUNLIT_NITS_FILE;
    }
    *out = image;
    return SUNLIT_OK;
}

/* Whether the file just written at `temporary` reads back whole: its
 * header says width x height x channels and every scanline decodes. The
 * check is needed because OpenImageIO 2.4's OpenEXR writer does not report
 * a failed write: on a full disk write_image() and close() both succeed and
 * leave an empty or cut file, which the rename would put over the caller's
 * good one. The scanlines are read in bands so the check costs a band of
 * memory, not a second copy of the image. false with `why` on failure. */
bool reads_back(const char *temporary, int width, int height, int channels, std::string &why)
{
    std::unique_ptr<ImageInput> input = ImageInput::open(temporary);
    if (!input) {
        why = one_line(OIIO::geterror());
        return false;
    }
    const ImageSpec &spec = input->spec();
    if (spec.width != width || spec.height != height || spec.nchannels != channels) {
        why = "the written file reads back as " + std::to_string(spec.width) + "x" +
              std::to_string(spec.height) + "x" + std::to_string(spec.nchannels);
        return false;
    }
    const int band = 64;
    std::vector<float> scratch(size_t(band) * size_t(width) * size_t(channels));
    for (int top = 0; top < height; top += band) {
        int bottom = std::min(height, top + band);
        /* write() never asks for tiles: the file is in scanlines. */
        bool ok = input->read_scanlines(0, 0, spec.y + top, spec.y + bottom, 0, 0, channels,
                                        TypeDesc::FLOAT, scratch.data());
        if (!ok) {
            why = one_line(input->geterror());
            if (why.empty())
                why = "rows " + std::to_string(top) + ".." + std::to_string(bottom - 1) +
                      " do not read back";
            return false;
        }
    }
    input->close();
    return true;
}

/* white_luminance 0 leaves the attribute out. */
sunlit_status write(const char *path, int width, int height, int channels, TypeDesc format,
                    const void *pixels, TypeDesc pixel_type, double white_luminance)
{
    char temporary[4096];
    sunlit_status status = sunlit__temporary_path(path, temporary, sizeof temporary);
    if (status != SUNLIT_OK)
        return status;
    std::unique_ptr<ImageOutput> output = ImageOutput::create(path);
    if (!output) {
        std::string why = one_line(OIIO::geterror());
        return sunlit__fail(SUNLIT_ERROR_UNSUPPORTED, "%s: no image format for this name (%s)",
                            path, why.c_str());
    }
    ImageSpec spec(width, height, channels, format);
    if (format == TypeDesc::FLOAT)
        spec.attribute("compression", "zip");
    if (white_luminance > 0.0)
        spec.attribute("whiteLuminance", float(white_luminance));
    if (!output->open(temporary, spec)) {
        std::string why = one_line(output->geterror());
        std::remove(temporary);
        return sunlit__fail(SUNLIT_ERROR_IO, "%s: cannot create (%s)", path, why.c_str());
    }
    bool ok = output->write_image(pixel_type, pixels);
    std::string why = ok ? std::string() : one_line(output->geterror());
    if (!output->close() && ok) {
        ok = false;
        why = one_line(output->geterror());
    }
    if (ok && !reads_back(temporary, width, height, channels, why))
        ok = false;
    if (!ok) {
        std::remove(temporary);
        return sunlit__fail(SUNLIT_ERROR_IO, "%s: write failed (%s); the file is unchanged",
                            path, why.c_str());
    }
    return sunlit__replace_with_temporary(temporary, path);
}

} // namespace

extern "C" sunlit_status sunlit_image_load(const char *path, sunlit_image **out)
{
    if (!path || !out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_image_load: NULL argument");
    try {
        return load(path, out);
    } catch (const std::bad_alloc &) {
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY, "%s: out of memory while reading", path);
    } catch (const std::exception &e) {
        return sunlit__fail(SUNLIT_ERROR_FORMAT, "%s: %s", path, e.what());
    } catch (...) {
        return sunlit__fail(SUNLIT_ERROR_INTERNAL, "%s: unknown exception while reading", path);
    }
}

extern "C" sunlit_status sunlit_image_write_exr(const sunlit_image *image, const char *path)
{
    if (!image || !path)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_image_write_exr: NULL argument");
    /* OpenImageIO picks the format by the name: a residual named .png would
     * be written as an 8-bit picture, its sun and sky clipped, silently. */
    size_t length = std::strlen(path);
    if (length < 4 || strcasecmp(path + length - 4, ".exr") != 0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: an HDR map is written as OpenEXR: the name must end in .exr",
                            path);
    try {
        /* An assumed scale is not written down as if it were known. */
        double white = image->nits_source == SUNLIT_NITS_DEFAULT ? 0.0 : image->nits_per_unit;
        return write(path, image->width, image->height, 3, TypeDesc::FLOAT, image->rgb,
                     TypeDesc::FLOAT, white);
    } catch (const std::exception &e) {
        return sunlit__fail(SUNLIT_ERROR_IO, "%s: %s", path, e.what());
    } catch (...) {
        return sunlit__fail(SUNLIT_ERROR_INTERNAL, "%s: unknown exception while writing", path);
    }
}

extern "C" sunlit_status sunlit_image_write_ldr(const char *path, int width, int height,
                                                const uint8_t *srgb)
{
    if (!path || !srgb || width <= 0 || height <= 0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_image_write_ldr: bad argument");
    try {
        return write(path, width, height, 3, TypeDesc::UINT8, srgb, TypeDesc::UINT8, 0.0);
    } catch (const std::exception &e) {
        return sunlit__fail(SUNLIT_ERROR_IO, "%s: %s", path, e.what());
    } catch (...) {
        return sunlit__fail(SUNLIT_ERROR_INTERNAL, "%s: unknown exception while writing", path);
    }
}
