/*
 * fuzz_merl.c — the MERL binary reader (native/src/brdf/merl.c) on
 * arbitrary bytes: three int32 sizes, then 3 x n doubles. The sizes must be
 * checked against the file's length before anything is allocated, so a
 * 12-byte file claiming 90 x 90 x 180 samples allocates nothing. Resampled
 * onto a small 4 x 4 x 4 table to keep each run short.
 */
#include "fuzz_util.h"

#include <sunlit.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_scratch_path("input.binary");
    if (fuzz_write_file(path, data, size) != 0)
        return 0;
    sunlit_brdf *brdf = NULL;
    if (sunlit_brdf_load_merl(path, 4, 4, 4, &brdf) == SUNLIT_OK)
        sunlit_brdf_destroy(brdf);
    remove(path);
    return 0;
}
