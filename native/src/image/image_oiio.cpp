/*
 * image_oiio.cpp — image file I/O through OpenImageIO, the library's only
 * C++. Every entry point has C linkage and catches every exception: nothing
 * C++ crosses into the C side.
 */
#include "image.h"

#include <OpenImageIO/imageio.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <sys/stat.h>

namespace {

using OIIO::ImageInput;
using OIIO::ImageOutput;
using OIIO::ImageSpec;
using OIIO::TypeDesc;

/* Radiance's luminous efficacy of its RGB "watts": luminance in cd/m^2 =
 * 179 * (0.265 R + 0.670 G + 0.065 B) (Ward, Radiance manual, "pvalue"). */
constexpr double kRadianceEfficacy = 179.0;

std::string one_line(std::string text)
{
    for (char &c : text)
        if (c == '\n' || c == '\r')
            c = ' ';
    while (!text.empty() && text.back() == ' ')
        text.pop_back();
    return text;
}

sunlit_status load(const char *path, sunlit_image **out)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return sunlit__fail(SUNLIT_ERROR_IO, "%s: cannot open: %s", path, std::strerror(errno));
    if (S_ISDIR(st.st_mode))
        return sunlit__fail(SUNLIT_ERROR_IO, "%s: is a folder, not an image", path);
    if (st.st_size == 0)
        return sunlit__fail(SUNLIT_ERROR_FORMAT, "%s: the file is empty (0 bytes)", path);

    std::unique_ptr<ImageInput> input = ImageInput::open(path);
    if (!input) {
        std::string why = one_line(OIIO::geterror());
        return sunlit__fail(SUNLIT_ERROR_FORMAT, "%s: not an image OpenImageIO can read (%s)",
                            path, why.empty() ? "unknown format" : why.c_str());
    }
    const ImageSpec &spec = input->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) {
        return sunlit__fail(SUNLIT_ERROR_FORMAT, "%s: image of %d x %d pixels, %d channels", path,
                            spec.width, spec.height, spec.nchannels);
    }
    if (spec.depth > 1)
        return sunlit__fail(SUNLIT_ERROR_UNSUPPORTED, "%s: volume images (depth %d) are not maps",
                            path, spec.depth);

    const int channels = spec.nchannels;
    const size_t pixels = size_t(spec.width) * size_t(spec.height);
    float *scratch = static_cast<float *>(
        sunlit__alloc_array(pixels, sizeof(float) * size_t(channels), path));
    if (!scratch)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    bool ok = input->read_image(0, 0, 0, channels, TypeDesc::FLOAT, scratch);
    if (!ok) {
        std::string why = one_line(input->geterror());
        std::free(scratch);
        return sunlit__fail(SUNLIT_ERROR_FORMAT, "%s: truncated or damaged pixel data (%s)", path,
                            why.empty() ? "read failed" : why.c_str());
    }

    sunlit_image *image = nullptr;
    sunlit_status status = sunlit__image_new(spec.width, spec.height, &image);
    if (status != SUNLIT_OK) {
        std::free(scratch);
        return status;
    }
    /* Grey maps are replicated; of more than 3 channels, the first three are
     * taken as R, G, B (OpenImageIO orders R, G, B, A first). */
    for (size_t i = 0; i < pixels; ++i) {
        const float *s = scratch + i * size_t(channels);
        float *d = image->rgb + i * 3;
        if (channels < 3) {
            d[0] = d[1] = d[2] = s[0];
        } else {
            d[0] = s[0];
            d[1] = s[1];
            d[2] = s[2];
        }
    }
    std::free(scratch);

    float white = spec.get_float_attribute("whiteLuminance", 0.0f);
    float exposure = spec.get_float_attribute("hdr:exposure", 0.0f);
    if (std::isfinite(white) && white > 0.0f) {
        image->nits_per_unit = white;
        image->nits_source = SUNLIT_NITS_FILE;
    } else if (std::isfinite(exposure) && exposure > 0.0f) {
        /* Radiance EXPOSURE: pixels were multiplied by it, so one pixel unit is
         * 1 / EXPOSURE Radiance watts, i.e. 179 / EXPOSURE cd/m^2. */
        image->nits_per_unit = kRadianceEfficacy / exposure;
        image->nits_source = SUNLIT_NITS_FILE;
    }
    *out = image;
    return SUNLIT_OK;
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
    if (!ok) {
        std::remove(temporary);
        return sunlit__fail(SUNLIT_ERROR_IO, "%s: write failed (%s)", path, why.c_str());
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
