/*
 * fuzz_detect.c — detection, analysis and compensation on arbitrary pixel
 * data and sizes. Byte 0 gives the width (1..64), byte 1 the height
 * (1..32), byte 2 the options (bit 0: the IES ratio instead of the fixed
 * one; bit 1: a calibrated map, nits_per_unit 1000); the rest are the
 * pixels as raw floats, so NaN, Inf, negatives, denormals and 3e38 all
 * occur. Pixels the input does not cover are zero.
 */
#include "fuzz_util.h"

#include <sunlit.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 3)
        return 0;
    int width = 1 + data[0] % 64, height = 1 + data[1] % 32;
    unsigned options = data[2];
    data += 3;
    size -= 3;
    size_t count = (size_t)width * height * 3;
    float *rgb = calloc(count, sizeof *rgb);
    if (!rgb)
        return 0;
    size_t bytes = size < count * sizeof *rgb ? size : count * sizeof *rgb;
    memcpy(rgb, data, bytes);

    sunlit_image *map = NULL;
    if (sunlit_image_create(width, height, rgb, &map) != SUNLIT_OK) {
        free(rgb);
        return 0;
    }
    free(rgb);
    if (options & 2)
        (void)sunlit_image_set_nits_per_unit(map, 1000.0);

    sunlit_extraction *extraction = NULL;
    if (sunlit_detect(map, NULL, &extraction) == SUNLIT_OK) {
        sunlit_analysis analysis;
        sunlit_analysis_init(&analysis);
        (void)sunlit_analyze(map, extraction, &analysis);

        sunlit_compensation_params params;
        sunlit_compensation_params_init(&params);
        if (options & 1)
            params.ratio_mode = SUNLIT_RATIO_IES;
        sunlit_compensation compensation;
        sunlit_compensation_init(&compensation);
        (void)sunlit_correct_compensate(map, extraction, &params, &compensation);

        sunlit_image *residual = NULL;
        if (sunlit_extraction_residual(extraction, map, &residual) == SUNLIT_OK)
            sunlit_image_release(residual);
        sunlit_extraction_destroy(extraction);
    }
    sunlit_image_release(map);
    return 0;
}
