/*
 * tzif.c — the UTC offset of an IANA time zone at an instant, read from
 * the system's tz database (TZif files, RFC 8536), and the offset of a
 * local clock time there.
 *
 * Why its own reader: the C library's localtime_r() reads only the zone
 * named by the process-wide TZ variable, and changing it (setenv, tzset)
 * is not thread-safe, while the library is used from threads. The files
 * are small (a few kB) and read on each call; nothing is cached, so every
 * call is independent and thread-safe.
 *
 * A TZif file (RFC 8536 section 3): a 44-byte header ("TZif", version,
 * six counts), the version-1 data block with 32-bit transition times,
 * and for versions 2 and later a second header and data block with 64-bit
 * times, then a footer holding a POSIX TZ string (RFC 8536 section 3.3,
 * POSIX.1-2017 section 8.3) for instants after the last transition:
 * recent tzdata ("slim" files) lists transitions only up to 2037 or even
 * just to the last rule change, leaving every later year to the footer.
 */
#include "../core/core.h"
#include "../sampling/sampling.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TZ_DEFAULT_DIR "/usr/share/zoneinfo"
/* Real zone files are under 5 kB; a cap keeps a hostile file harmless. */
#define TZ_MAX_FILE_BYTES (1 << 20)
#define TZ_MAX_TYPES 256

typedef struct tz_type {
    int32_t utoff; /* seconds east of UTC */
    int is_dst;
    char abbreviation[SUNLIT_TIME_ZONE_ABBREVIATION_SIZE];
} tz_type;

/* One rule of a POSIX TZ string: when daylight saving starts or ends. */
typedef struct posix_rule {
    char kind; /* 'J' (Jn, 1..365, no Feb 29), 'D' (n, 0..365), 'M' (Mm.w.d) */
    int day, week, month;
    int32_t time; /* seconds after local midnight, may be < 0 or > 24 h */
} posix_rule;

typedef struct posix_tz {
    int present, has_dst;
    tz_type std, dst;
    posix_rule start, end;
} posix_tz;

typedef struct tz_zone {
    int64_t *times; /* transition instants, Unix seconds, ascending */
    unsigned char *indices;
    int64_t time_count;
    tz_type types[TZ_MAX_TYPES];
    int type_count;
    posix_tz footer;
} tz_zone;

static void zone_free(tz_zone *z)
{
    free(z->times);
    free(z->indices);
    memset(z, 0, sizeof *z);
}

static int64_t read_be(const unsigned char *p, int bytes)
{
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i)
        v = (v << 8) | p[i];
    if (bytes == 4)
        return (int64_t)(int32_t)(uint32_t)v;
    return (int64_t)v;
}

/* ---- POSIX TZ strings ---- */

static const char *parse_abbreviation(const char *s, char *out)
{
    size_t n = 0;
    if (*s == '<') {
        ++s;
        while (*s && *s != '>') {
            if (n + 1 < SUNLIT_TIME_ZONE_ABBREVIATION_SIZE)
                out[n++] = *s;
            ++s;
        }
        if (*s != '>')
            return NULL;
        ++s;
    } else {
        while (isalpha((unsigned char)*s)) {
            if (n + 1 < SUNLIT_TIME_ZONE_ABBREVIATION_SIZE)
                out[n++] = *s;
            ++s;
        }
    }
    out[n] = '\0';
    return n >= 3 ? s : NULL;
}

/* [+-]hh[:mm[:ss]], hours up to 167 (RFC 8536 section 3.3.1). */
static const char *parse_hms(const char *s, int32_t *seconds)
{
    int sign = 1;
    if (*s == '+' || *s == '-')
        sign = *s++ == '-' ? -1 : 1;
    if (!isdigit((unsigned char)*s))
        return NULL;
    long h = 0, m = 0, sec = 0;
    while (isdigit((unsigned char)*s) && h <= 167)
        h = h * 10 + (*s++ - '0');
    if (*s == ':') {
        ++s;
        if (!isdigit((unsigned char)*s))
            return NULL;
        while (isdigit((unsigned char)*s) && m < 60)
            m = m * 10 + (*s++ - '0');
        if (*s == ':') {
            ++s;
            if (!isdigit((unsigned char)*s))
                return NULL;
            while (isdigit((unsigned char)*s) && sec < 60)
                sec = sec * 10 + (*s++ - '0');
        }
    }
    if (h > 167 || m > 59 || sec > 59)
        return NULL;
    *seconds = (int32_t)(sign * (h * 3600 + m * 60 + sec));
    return s;
}

static const char *parse_number(const char *s, int *out)
{
    if (!isdigit((unsigned char)*s))
        return NULL;
    int v = 0;
    while (isdigit((unsigned char)*s) && v < 10000)
        v = v * 10 + (*s++ - '0');
    *out = v;
    return s;
}

static const char *parse_rule(const char *s, posix_rule *r)
{
    memset(r, 0, sizeof *r);
    if (*s == 'M') {
        r->kind = 'M';
        if (!(s = parse_number(s + 1, &r->month)) || *s++ != '.' ||
            !(s = parse_number(s, &r->week)) || *s++ != '.' || !(s = parse_number(s, &r->day)))
            return NULL;
        if (r->month < 1 || r->month > 12 || r->week < 1 || r->week > 5 || r->day > 6)
            return NULL;
    } else if (*s == 'J') {
        r->kind = 'J';
        if (!(s = parse_number(s + 1, &r->day)) || r->day < 1 || r->day > 365)
            return NULL;
    } else {
        r->kind = 'D';
        if (!(s = parse_number(s, &r->day)) || r->day > 365)
            return NULL;
    }
    r->time = 2 * 3600; /* POSIX: 02:00:00 when not given */
    if (*s == '/' && !(s = parse_hms(s + 1, &r->time)))
        return NULL;
    return s;
}

/* 0 on success; an empty string means "no rule" (present stays 0). */
static int parse_posix(const char *s, posix_tz *tz)
{
    memset(tz, 0, sizeof *tz);
    if (!*s)
        return 0;
    int32_t offset;
    if (!(s = parse_abbreviation(s, tz->std.abbreviation)) || !(s = parse_hms(s, &offset)))
        return -1;
    /* POSIX offsets are west of UTC: "CET-1" is UTC+1. */
    tz->std.utoff = -offset;
    tz->present = 1;
    if (!*s)
        return 0;
    if (!(s = parse_abbreviation(s, tz->dst.abbreviation)))
        return -1;
    tz->has_dst = 1;
    tz->dst.is_dst = 1;
    tz->dst.utoff = tz->std.utoff + 3600;
    if (*s && *s != ',') {
        if (!(s = parse_hms(s, &offset)))
            return -1;
        tz->dst.utoff = -offset;
    }
    /* Without rules POSIX leaves the dates to the implementation; every
     * TZif footer with daylight saving has them (RFC 8536 section 3.3). */
    if (*s++ != ',' || !(s = parse_rule(s, &tz->start)) || *s++ != ',' ||
        !(s = parse_rule(s, &tz->end)) || *s)
        return -1;
    return 0;
}

/* Days from 1970-01-01 of a proleptic Gregorian date (H. Hinnant's
 * days_from_civil). */
static int64_t days_from_civil(int64_t y, int m, int d)
{
    y -= m <= 2;
    int64_t era = (y >= 0 ? y : y - 399) / 400;
    int64_t yoe = y - era * 400;
    int64_t doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
    int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    return era * 146097 + doe - 719468;
}

static int is_leap(int64_t y)
{
    return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
}

static int64_t floor_div(int64_t a, int64_t b)
{
    int64_t q = a / b;
    return (a % b != 0 && ((a < 0) != (b < 0))) ? q - 1 : q;
}

static int64_t year_of(int64_t unix_seconds)
{
    /* civil_from_days, the year only. */
    int64_t z = floor_div(unix_seconds, 86400) + 719468;
    int64_t era = (z >= 0 ? z : z - 146096) / 146097;
    int64_t doe = z - era * 146097;
    int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    int64_t mp = (5 * doy + 2) / 153;
    int m = (int)(mp < 10 ? mp + 3 : mp - 9);
    return yoe + era * 400 + (m <= 2);
}

/* The local-midnight day (days from 1970) on which rule r falls in year y. */
static int64_t rule_day(const posix_rule *r, int64_t y)
{
    int64_t jan1 = days_from_civil(y, 1, 1);
    if (r->kind == 'J') /* 1..365, February 29 never counted */
        return jan1 + r->day - 1 + (is_leap(y) && r->day >= 60);
    if (r->kind == 'D')
        return jan1 + r->day;
    /* Mm.w.d: day d (0 = Sunday) of week w (5 = the last) of month m. */
    int64_t first = days_from_civil(y, r->month, 1);
    int weekday = (int)(((first + 4) % 7 + 7) % 7); /* 1970-01-01 was a Thursday */
    int64_t day = first + ((r->day - weekday) % 7 + 7) % 7 + 7 * (r->week - 1);
    static const int lengths[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    int length = lengths[r->month - 1] + (r->month == 2 && is_leap(y));
    while (day >= first + length)
        day -= 7;
    return day;
}

static const tz_type *posix_type_at(const posix_tz *tz, int64_t t)
{
    if (!tz->has_dst)
        return &tz->std;
    /* The latest start or end of daylight saving at or before t, among the
     * events of the years around t's (a rule time past midnight or a
     * southern season crosses the calendar year). The start is given in
     * standard time, the end in daylight time (POSIX). */
    int64_t y = year_of(t), latest = INT64_MIN;
    const tz_type *type = &tz->std;
    for (int64_t year = y - 1; year <= y + 1; ++year) {
        int64_t start = rule_day(&tz->start, year) * 86400 + tz->start.time - tz->std.utoff;
        int64_t end = rule_day(&tz->end, year) * 86400 + tz->end.time - tz->dst.utoff;
        if (start <= t && start > latest) {
            latest = start;
            type = &tz->dst;
        }
        if (end <= t && end > latest) {
            latest = end;
            type = &tz->std;
        }
    }
    return type;
}

/* ---- the file ---- */

static sunlit_status fail_file(const char *path, const char *problem)
{
    return sunlit__fail(SUNLIT_ERROR_IO, "time zone file %s: %s", path, problem);
}

static sunlit_status zone_path(const char *zone, char *path, size_t capacity)
{
    if (!zone || !*zone)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "time zone: the name is empty");
    /* IANA names are letters, digits and "/_+-", with no ".." part: a
     * name can never leave the zone directory. */
    for (const char *c = zone; *c; ++c)
        if (!(isalnum((unsigned char)*c) || *c == '/' || *c == '_' || *c == '-' ||
              *c == '+') ||
            (c[0] == '/' && (c == zone || c[1] == '/' || c[1] == '\0')))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "time zone '%s' is not an IANA zone name (like "
                                "Europe/Berlin)",
                                zone);
    const char *dir = getenv("TZDIR");
    if (!dir || !*dir)
        dir = TZ_DEFAULT_DIR;
    int n = snprintf(path, capacity, "%s/%s", dir, zone);
    if (n < 0 || (size_t)n >= capacity)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "time zone '%s': name too long",
                            zone);
    return SUNLIT_OK;
}

static sunlit_status parse_tzif(const char *path, const unsigned char *data, size_t size,
                                tz_zone *z)
{
    if (size < 44 || memcmp(data, "TZif", 4) != 0)
        return fail_file(path, "not a TZif file (no \"TZif\" magic)");
    int version = data[4] == 0 ? 1 : data[4] - '0';
    if (version < 1 || version > 9)
        return fail_file(path, "unknown TZif version");
    const unsigned char *p = data;
    int time_bytes = 4;
    for (int pass = 0; pass < 2; ++pass) {
        if ((size_t)(p - data) + 44 > size || memcmp(p, "TZif", 4) != 0)
            return fail_file(path, "truncated or damaged header");
        int64_t isutcnt = read_be(p + 20, 4), isstdcnt = read_be(p + 24, 4),
                leapcnt = read_be(p + 28, 4), timecnt = read_be(p + 32, 4),
                typecnt = read_be(p + 36, 4), charcnt = read_be(p + 40, 4);
        if (isutcnt < 0 || isstdcnt < 0 || leapcnt < 0 || timecnt < 0 || timecnt > INT_MAX ||
            typecnt < 1 ||
            typecnt > TZ_MAX_TYPES || charcnt < 0 || (isutcnt && isutcnt != typecnt) ||
            (isstdcnt && isstdcnt != typecnt))
            return fail_file(path, "header counts out of range");
        p += 44;
        size_t block = (size_t)timecnt * time_bytes + (size_t)timecnt + (size_t)typecnt * 6 +
                       (size_t)charcnt + (size_t)leapcnt * (time_bytes + 4) +
                       (size_t)isstdcnt + (size_t)isutcnt;
        if ((size_t)(p - data) + block > size)
            return fail_file(path, "data block shorter than its header says");
        /* Version 1 readers stop after the first block; later versions
         * skip it and read the 64-bit one. */
        if (version >= 2 && pass == 0) {
            p += block;
            time_bytes = 8;
            continue;
        }
        z->time_count = timecnt;
        z->times = sunlit__alloc_array((size_t)(timecnt ? timecnt : 1), sizeof(int64_t),
                                       "time zone transitions");
        z->indices = sunlit__alloc_array((size_t)(timecnt ? timecnt : 1), 1,
                                         "time zone transitions");
        if (!z->times || !z->indices)
            return SUNLIT_ERROR_OUT_OF_MEMORY;
        for (int64_t i = 0; i < timecnt; ++i) {
            z->times[i] = read_be(p + i * time_bytes, time_bytes);
            if (i && z->times[i] <= z->times[i - 1])
                return fail_file(path, "transition times are not ascending");
        }
        p += timecnt * time_bytes;
        for (int64_t i = 0; i < timecnt; ++i) {
            z->indices[i] = p[i];
            if (p[i] >= typecnt)
                return fail_file(path, "a transition names a missing local time type");
        }
        p += timecnt;
        const unsigned char *chars = p + typecnt * 6;
        z->type_count = (int)typecnt;
        for (int64_t i = 0; i < typecnt; ++i) {
            tz_type *t = &z->types[i];
            t->utoff = (int32_t)read_be(p + 6 * i, 4);
            t->is_dst = p[6 * i + 4] != 0;
            int index = p[6 * i + 5];
            if (t->utoff == INT32_MIN || index >= charcnt + (charcnt == 0))
                return fail_file(path, "a local time type is out of range");
            size_t k = 0;
            while (index + (int64_t)k < charcnt && chars[index + k] &&
                   k + 1 < sizeof t->abbreviation) {
                t->abbreviation[k] = (char)chars[index + k];
                ++k;
            }
            t->abbreviation[k] = '\0';
        }
        p += block - (size_t)timecnt * time_bytes - (size_t)timecnt;
        break;
    }
    if (version >= 2) {
        /* Footer: "\n" TZ string "\n". */
        size_t at = (size_t)(p - data);
        if (at >= size || data[at] != '\n')
            return fail_file(path, "no footer after the 64-bit data");
        const unsigned char *end = memchr(data + at + 1, '\n', size - at - 1);
        if (!end || end - (data + at + 1) > 255)
            return fail_file(path, "unterminated footer");
        char text[256];
        size_t n = (size_t)(end - (data + at + 1));
        memcpy(text, data + at + 1, n);
        text[n] = '\0';
        if (parse_posix(text, &z->footer))
            return sunlit__fail(SUNLIT_ERROR_IO,
                                "time zone file %s: cannot read its TZ rule \"%s\"", path,
                                text);
    }
    return SUNLIT_OK;
}

static sunlit_status zone_load(const char *zone, tz_zone *z)
{
    memset(z, 0, sizeof *z);
    char path[1024];
    sunlit_status status = zone_path(zone, path, sizeof path);
    if (status != SUNLIT_OK)
        return status;
    FILE *f = NULL;
    if (sunlit__open_input(path, "a TZif file", &f) != SUNLIT_OK) {
        /* A zone that is a folder (Europe) is no zone either. */
        int error = errno;
        return sunlit__fail(error == ENOENT || error == EISDIR ? SUNLIT_ERROR_INVALID_ARGUMENT
                                                               : SUNLIT_ERROR_IO,
                            "time zone '%s': cannot open %s (%s); the IANA tz database "
                            "(Debian package tzdata) is read from /usr/share/zoneinfo or "
                            "$TZDIR",
                            zone, path, error == ENODEV ? "not a regular file" : strerror(error));
    }
    unsigned char *data = malloc(TZ_MAX_FILE_BYTES);
    if (!data) {
        fclose(f);
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY, "time zone: out of memory");
    }
    size_t size = fread(data, 1, TZ_MAX_FILE_BYTES, f);
    int error = ferror(f);
    fclose(f);
    if (error)
        status = fail_file(path, "read error");
    else
        status = parse_tzif(path, data, size, z);
    free(data);
    if (status != SUNLIT_OK)
        zone_free(z);
    return status;
}

/* The local time type in effect at Unix time t. */
static const tz_type *type_at(const tz_zone *z, int64_t t)
{
    if (z->time_count == 0 || t < z->times[0]) {
        /* Before the first transition: time type 0 (RFC 8536 3.2); a file
         * without transitions may carry its rule in the footer alone. */
        if (z->time_count == 0 && z->footer.present)
            return posix_type_at(&z->footer, t);
        return &z->types[0];
    }
    if (t >= z->times[z->time_count - 1] && z->footer.present)
        return posix_type_at(&z->footer, t);
    /* times[0] <= t here: the last transition at or before t. */
    int last = sunlit__search_sorted_i64(z->times, (int)z->time_count, t);
    return &z->types[z->indices[last]];
}

static void fill(const tz_type *t, sunlit_time_zone_offset *out)
{
    sunlit_time_zone_offset_init(out);
    out->utc_offset_hours = t->utoff / 3600.0;
    out->is_dst = t->is_dst;
    memcpy(out->abbreviation, t->abbreviation, sizeof out->abbreviation);
}

sunlit_status sunlit_time_zone_offset_at(const char *zone, double unix_seconds,
                                         sunlit_time_zone_offset *out)
{
    sunlit_status status =
        SUNLIT__STRUCT_CHECK(sunlit_time_zone_offset, out, "sunlit_time_zone_offset_at");
    if (status != SUNLIT_OK)
        return status;
    if (!isfinite(unix_seconds) || fabs(unix_seconds) > 1e15)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_time_zone_offset_at: instant %g is not a usable Unix time",
                            unix_seconds);
    tz_zone z;
    status = zone_load(zone, &z);
    if (status != SUNLIT_OK)
        return status;
    sunlit_time_zone_offset result;
    fill(type_at(&z, (int64_t)floor(unix_seconds)), &result);
    result.kind = SUNLIT_LOCAL_TIME_UNIQUE;
    zone_free(&z);
    return SUNLIT__STRUCT_OUT(sunlit_time_zone_offset, out, &result,
                              "sunlit_time_zone_offset_at");
}

sunlit_status sunlit_time_zone_localize(const char *zone, sunlit_datetime *time,
                                        sunlit_time_zone_offset *out)
{
    const char *f = "sunlit_time_zone_localize";
    /* time is read and written: its size is checked once, here. */
    sunlit_datetime check;
    sunlit_datetime_init(&check);
    sunlit_status status = SUNLIT__STRUCT_IN(sunlit_datetime, &check, time, f);
    if (status == SUNLIT_OK && out)
        status = SUNLIT__STRUCT_CHECK(sunlit_time_zone_offset, out, f);
    if (status != SUNLIT_OK)
        return status;
    check.utc_offset_hours = 0.0; /* ignored on input */
    status = sunlit_datetime_validate(&check);
    if (status != SUNLIT_OK)
        return status;
    tz_zone z;
    status = zone_load(zone, &z);
    if (status != SUNLIT_OK)
        return status;
    /* The local clock as if it were UTC, whole seconds (the fraction does
     * not move a transition, which falls on whole seconds). */
    int64_t local = days_from_civil(check.year, check.month, check.day) * 86400 +
                    (int64_t)check.hour * 3600 + (int64_t)check.minute * 60 +
                    (int64_t)floor(check.second);
    /* The offsets a day before and after bracket any transition near the
     * clock time (transitions are months apart). An offset o fits when the
     * instant local - o has offset o. Like Python's zoneinfo with fold=0:
     * a repeated hour (autumn) takes the first, pre-transition offset; a
     * skipped hour (spring) is read with the offset before the gap. */
    const tz_type *before = type_at(&z, local - 86400);
    const tz_type *after = type_at(&z, local + 86400);
    int before_fits = type_at(&z, local - before->utoff)->utoff == before->utoff;
    int after_fits = type_at(&z, local - after->utoff)->utoff == after->utoff;
    const tz_type *used;
    sunlit_local_time_kind kind;
    if (before_fits && after_fits && before->utoff != after->utoff) {
        used = before;
        kind = SUNLIT_LOCAL_TIME_REPEATED;
    } else if (before_fits) {
        used = before;
        kind = SUNLIT_LOCAL_TIME_UNIQUE;
    } else if (after_fits) {
        used = after;
        kind = SUNLIT_LOCAL_TIME_UNIQUE;
    } else {
        used = before;
        kind = SUNLIT_LOCAL_TIME_SKIPPED;
    }
    sunlit_time_zone_offset result;
    fill(used, &result);
    result.kind = kind;
    zone_free(&z);
    check.utc_offset_hours = result.utc_offset_hours;
    if (out)
        SUNLIT__STRUCT_OUT(sunlit_time_zone_offset, out, &result, f); /* checked above */
    return SUNLIT__STRUCT_OUT(sunlit_datetime, time, &check, f); /* checked above */
}

void sunlit_time_zone_offset_init(sunlit_time_zone_offset *value)
{
    if (!value)
        return;
    memset(value, 0, sizeof *value);
    value->size = sizeof *value;
}
