/*
 * fuzz_datetime.c — sunlit_datetime_parse (ISO 8601 date and time, the
 * CLI's --time) on arbitrary text. What it accepts must validate, convert to
 * a Julian day and format again without trouble.
 */
#include "fuzz_util.h"

#include <sunlit.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 256)
        return 0; /* dates are short; longer inputs only slow the search */
    char text[257];
    memcpy(text, data, size);
    text[size] = '\0';
    sunlit_datetime time;
    sunlit_datetime_init(&time);
    if (sunlit_datetime_parse(text, &time) != SUNLIT_OK)
        return 0;
    if (sunlit_datetime_validate(&time) != SUNLIT_OK)
        __builtin_trap(); /* parse accepted what validate refuses */
    double jd = 0.0;
    if (sunlit_datetime_to_julian_day(&time, &jd) == SUNLIT_OK) {
        sunlit_datetime back;
        sunlit_datetime_init(&back);
        (void)sunlit_datetime_from_julian_day(jd, time.utc_offset_hours, &back);
    }
    char formatted[128];
    (void)sunlit_datetime_format(&time, 3, formatted, sizeof formatted);
    return 0;
}
