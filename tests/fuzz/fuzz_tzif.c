/*
 * fuzz_tzif.c — the TZif reader (native/src/tz/tzif.c, RFC 8536) on
 * arbitrary bytes. The reader finds zones under $TZDIR, so each input is
 * written as the zone "Fuzz/Zone" of a scratch folder that TZDIR points to,
 * then asked for offsets at instants before, inside and after any table
 * (the far ones exercise the footer's POSIX TZ rule) and to localize a
 * civil time.
 */
#include "fuzz_util.h"

#include <sunlit.h>
#include <sys/stat.h>

static const char *zone_file(void)
{
    static char path[600];
    if (path[0])
        return path;
    const char *dir = fuzz_scratch_path("tzdir");
    char folder[600];
    snprintf(folder, sizeof folder, "%s/Fuzz", dir);
    mkdir(dir, 0700);
    mkdir(folder, 0700);
    setenv("TZDIR", dir, 1);
    snprintf(path, sizeof path, "%s/Zone", folder);
    return path;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (fuzz_write_file(zone_file(), data, size) != 0)
        return 0;
    static const double instants[] = {-1e12, -2208988800.0, 0.0, 1719792000.0,
                                      4102444800.0, 1e12};
    for (size_t i = 0; i < sizeof instants / sizeof instants[0]; ++i) {
        sunlit_time_zone_offset offset;
        sunlit_time_zone_offset_init(&offset);
        if (sunlit_time_zone_offset_at("Fuzz/Zone", instants[i], &offset) != SUNLIT_OK)
            return 0; /* a damaged file fails the same way every time */
    }
    sunlit_datetime time;
    sunlit_datetime_init(&time);
    time.year = 2024;
    time.month = 3;
    time.day = 31;
    time.hour = 2;
    time.minute = 30;
    sunlit_time_zone_offset offset;
    sunlit_time_zone_offset_init(&offset);
    (void)sunlit_time_zone_localize("Fuzz/Zone", &time, &offset);
    return 0;
}
