/*
 * text_oiio.cpp — labels drawn on 8-bit sRGB pictures (sunlit_ldr_draw_text)
 * with OpenImageIO's FreeType text renderer (ImageBufAlgo::render_text). The
 * only work here is finding a font: OpenImageIO looks for its own default
 * font by name and does not find one on a plain Debian system, so a full
 * path is given when one of the usual files exists. Every entry point has C
 * linkage and catches every exception.
 */
#include "image.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>

#include <sys/stat.h>

namespace {

/* Where common systems install a plain sans-serif TrueType font, DejaVu
 * Sans first (Debian's and Ubuntu's fonts-dejavu-core, Arch's ttf-dejavu,
 * Fedora's dejavu-sans-fonts), then other free families and macOS's Arial. */
const char *const kFontFiles[] = {
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/local/share/fonts/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/freefont/FreeSans.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
    "/Library/Fonts/Arial.ttf",
};

bool is_file(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* The font to use: 0 with *font set (a path, or "" for OpenImageIO's own
 * search), or a failure status already recorded. */
sunlit_status find_font(int height_px, std::string *font)
{
    const char *explicit_font = std::getenv("SUNLIT_FONT");
    if (explicit_font && explicit_font[0]) {
        if (!is_file(explicit_font))
            return sunlit__fail(SUNLIT_ERROR_IO,
                                "sunlit_ldr_draw_text: $SUNLIT_FONT %s is not a font file",
                                explicit_font);
        *font = explicit_font;
        return SUNLIT_OK;
    }
    for (const char *path : kFontFiles) {
        if (is_file(path)) {
            *font = path;
            return SUNLIT_OK;
        }
    }
    /* None of the usual files: OpenImageIO's own search ($OPENIMAGEIO_FONTS,
     * ~/fonts, /usr/share/fonts, ...) for its default font. */
    if (OIIO::ImageBufAlgo::text_size("M", height_px, "").defined()) {
        font->clear();
        return SUNLIT_OK;
    }
    return sunlit__fail(SUNLIT_ERROR_UNSUPPORTED,
                        "sunlit_ldr_draw_text: no font found: set $SUNLIT_FONT to a TrueType "
                        "file, or install DejaVu Sans (Debian: fonts-dejavu-core; looked in "
                        "%s and the other usual folders, and OpenImageIO's font path)",
                        kFontFiles[0]);
}

sunlit_status draw_text(uint8_t *srgb, int width, int height, int x, int y, int height_px,
                        const uint8_t rgb[3], const char *text, int *text_width_px)
{
    if (!text)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_ldr_draw_text: text is NULL");
    if (height_px < 4 || height_px > 512)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_ldr_draw_text: text_height_px %d is outside 4..512",
                            height_px);
    if (srgb && (width <= 0 || height <= 0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_ldr_draw_text: the picture is %d x %d", width, height);
    if (srgb && !rgb)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_ldr_draw_text: rgb is NULL");
    if (std::strchr(text, '\n'))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_ldr_draw_text: text holds a line feed (one line only)");
    std::string font;
    sunlit_status status = find_font(height_px, &font);
    if (status != SUNLIT_OK)
        return status;
    OIIO::ROI extent = OIIO::ImageBufAlgo::text_size(text[0] ? text : " ", height_px, font);
    if (!extent.defined())
        return sunlit__fail(SUNLIT_ERROR_UNSUPPORTED,
                            "sunlit_ldr_draw_text: the font %s cannot be read",
                            font.empty() ? "(OpenImageIO's default)" : font.c_str());
    if (text_width_px)
        *text_width_px = text[0] ? extent.xend - extent.xbegin : 0;
    if (!srgb || !text[0])
        return SUNLIT_OK;
    /* The caller's pixels, wrapped (not copied) as an 8-bit RGB buffer. */
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
    OIIO::ImageBuf picture(spec, srgb);
    const float colour[3] = {rgb[0] / 255.0f, rgb[1] / 255.0f, rgb[2] / 255.0f};
    int halo = std::max(1, height_px / 12);
    if (!OIIO::ImageBufAlgo::render_text(picture, x, y, text, height_px, font, colour,
                                         OIIO::ImageBufAlgo::TextAlignX::Left,
                                         OIIO::ImageBufAlgo::TextAlignY::Baseline, halo))
        return sunlit__fail(SUNLIT_ERROR_INTERNAL, "sunlit_ldr_draw_text: %s",
                            picture.geterror().c_str());
    return SUNLIT_OK;
}

} // namespace

extern "C" sunlit_status sunlit_ldr_draw_text(uint8_t *srgb, int width, int height, int x, int y,
                                              int text_height_px, const uint8_t rgb[3],
                                              const char *text, int *text_width_px)
{
    try {
        return draw_text(srgb, width, height, x, y, text_height_px, rgb, text, text_width_px);
    } catch (const std::exception &e) {
        return sunlit__fail(SUNLIT_ERROR_INTERNAL, "sunlit_ldr_draw_text: %s", e.what());
    } catch (...) {
        return sunlit__fail(SUNLIT_ERROR_INTERNAL, "sunlit_ldr_draw_text: unknown exception");
    }
}
