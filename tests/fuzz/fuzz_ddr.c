/*
 * fuzz_ddr.c — the DDR/SDR reader (native/src/brdf/ddr.c) on arbitrary
 * bytes. The reader takes a path only, so each input goes through a scratch
 * file. A table that loads is also prepared (its sampling tables built) and
 * evaluated, since a reader that accepts a file promises a usable table.
 */
#include "fuzz_util.h"

#include <sunlit.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_scratch_path("input.ddr");
    if (fuzz_write_file(path, data, size) != 0)
        return 0;
    sunlit_brdf *brdf = NULL;
    if (sunlit_brdf_load_ddr(path, &brdf) == SUNLIT_OK) {
        if (sunlit_brdf_prepare(brdf) == SUNLIT_OK) {
            double rgb[3];
            sunlit_brdf_evaluate_angles(brdf, 30.0, 20.0, 45.0, rgb);
        }
        sunlit_brdf_destroy(brdf);
    }
    remove(path);
    return 0;
}
