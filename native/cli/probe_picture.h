/*
 * probe_picture.h — the probe's pictures: linear renders placed side by
 * side in a strip, the exposure that makes the grey card mid grey, the
 * sRGB encoding, and each panel's label.
 */
#ifndef SUNLIT_CLI_PROBE_PICTURE_H
#define SUNLIT_CLI_PROBE_PICTURE_H

#include "sunlit.h"

/* The linear value an 18% grey card lit as the scene's light lights it
 * should have on screen: the photographer's exposure puts the card at
 * mid grey, linear 0.18 (sRGB code 118 of 255). */
#define PROBE_MID_GREY 0.18

/* The exposure (a factor on linear values) that brings `lit_mean` to mid
 * grey; 1 when lit_mean is not a positive finite number (a black render). */
double probe_exposure(double lit_mean);

/* Panel `panel` of a strip of `panels` panels, each width x height: copy
 * the linear RGB (`channels` floats a pixel, the first three used) into
 * the float strip (x 3, may be NULL) and its sRGB encoding after
 * `exposure` into the 8-bit strip (x 3, may be NULL; IEC 61966-2-1,
 * clipped to [0, 1]). */
void probe_picture_place(const float *rgb, int channels, int width, int height, int panel,
                         int panels, double exposure, float *linear_strip, uint8_t *srgb_strip);

/* Write `text` in the top-left corner of panel `panel` (light grey with a
 * dark halo, about a twentieth of the panel's width high, at least 10
 * pixels, smaller when the text would not fit). The library's status. */
sunlit_status probe_picture_label(uint8_t *srgb_strip, int width, int height, int panel,
                                  int panels, const char *text);

#endif
