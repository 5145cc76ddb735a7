/*
 * probe_picture.c — see probe_picture.h.
 */
#include "probe_picture.h"

#include <math.h>
#include <stddef.h>

double probe_exposure(double lit_mean)
{
    if (!(lit_mean > 0.0) || !isfinite(lit_mean))
        return 1.0;
    return PROBE_MID_GREY / lit_mean;
}

/* IEC 61966-2-1 sRGB encoding of a linear value, clipped to [0, 1], to
 * the nearest 8-bit code. */
static uint8_t srgb_code(double linear)
{
    if (!(linear > 0.0))
        return 0;
    if (linear >= 1.0)
        return 255;
    double v = linear <= 0.0031308 ? 12.92 * linear : 1.055 * pow(linear, 1.0 / 2.4) - 0.055;
    return (uint8_t)(v * 255.0 + 0.5);
}

void probe_picture_place(const float *rgb, int channels, int width, int height, int panel,
                         int panels, double exposure, float *linear_strip, uint8_t *srgb_strip)
{
    int64_t strip_width = (int64_t)width * panels;
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            const float *p = rgb + (int64_t)channels * ((int64_t)y * width + x);
            int64_t at = 3 * ((int64_t)y * strip_width + (int64_t)panel * width + x);
            for (int c = 0; c < 3; ++c) {
                if (linear_strip)
                    linear_strip[at + c] = p[c];
                if (srgb_strip)
                    srgb_strip[at + c] = srgb_code(exposure * p[c]);
            }
        }
    }
}

sunlit_status probe_picture_label(uint8_t *srgb_strip, int width, int height, int panel,
                                  int panels, const char *text)
{
    int size = width / 20 < 10 ? 10 : width / 20;
    if (size > height / 3)
        size = height / 3 < 4 ? 4 : height / 3;
    const uint8_t colour[3] = {235, 235, 235};
    int margin = size / 2;
    /* A long name is set smaller rather than run into the next panel
     * (measured again at each size: hinted glyphs do not scale exactly). */
    int halo = size / 12 < 1 ? 1 : size / 12;
    for (;;) {
        int text_width = 0;
        sunlit_status status = sunlit_ldr_draw_text(NULL, 0, 0, 0, 0, size, colour, text,
                                                    &text_width);
        if (status != SUNLIT_OK)
            return status;
        if (text_width + halo <= width - 2 * margin || size <= 4)
            break;
        --size;
    }
    return sunlit_ldr_draw_text(srgb_strip, width * panels, height, panel * width + margin,
                                margin + size, size, colour, text, NULL);
}
