/*
 * datetime.c — civil time for the sun position: validation, Julian day and
 * back, ISO 8601 parsing and formatting.
 *
 * The calendar is the one SPA (Reda & Andreas 2004, section 3.1.1) assumes:
 * Gregorian from 1582-10-15, Julian before, astronomical year numbering.
 */
#include "solar.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* SPA's supported range (Reda & Andreas 2004, abstract and section 3). */
#define SOLAR_YEAR_MIN (-2000)
#define SOLAR_YEAR_MAX 6000

/* Largest UTC offset in use or allowed by ISO 8601 practice, hours
 * (real zones span -12 to +14; SPA checks |timezone| <= 18). */
#define SOLAR_MAX_UTC_OFFSET_H 18.0

/* First Julian day of the Gregorian calendar: 1582-10-15 00:00 UT is
 * JD 2299160.5 (Meeus, Astronomical Algorithms, ch. 7). */
#define GREGORIAN_START_JD 2299160.5

static int is_gregorian_date(int year, int month, int day)
{
    if (year != 1582)
        return year > 1582;
    if (month != 10)
        return month > 10;
    return day >= 15;
}

static int is_leap_year(int year)
{
    /* Julian rule before 1582 (every 4th year; astronomical numbering keeps
     * it valid for year <= 0), Gregorian after (Meeus ch. 7). */
    if (year < 1582)
        return year % 4 == 0;
    return (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
}

int sunlit__days_in_month(int year, int month)
{
    static const int days[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    if (month < 1 || month > 12)
        return 0;
    if (month == 2 && is_leap_year(year))
        return 29;
    return days[month - 1];
}

/* The fields of a datetime whose size is already checked. */
static sunlit_status validate_fields(const sunlit_datetime *time)
{
    if (time->year < SOLAR_YEAR_MIN || time->year > SOLAR_YEAR_MAX)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "datetime: year %d is outside %d..%d, the range of NREL SPA",
                            time->year, SOLAR_YEAR_MIN, SOLAR_YEAR_MAX);
    if (time->month < 1 || time->month > 12)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "datetime: month %d is outside 1..12", time->month);
    int length = sunlit__days_in_month(time->year, time->month);
    if (time->day < 1 || time->day > length)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "datetime: day %d is outside 1..%d for %04d-%02d%s", time->day,
                            length, time->year, time->month,
                            time->month == 2 && length == 28 ? " (not a leap year)" : "");
    if (time->year == 1582 && time->month == 10 && time->day > 4 && time->day < 15)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "datetime: 1582-10-%02d does not exist (the Julian calendar "
                            "ended on 1582-10-04, the Gregorian began on 1582-10-15)",
                            time->day);
    if (time->hour < 0 || time->hour > 24)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "datetime: hour %d is outside 0..24", time->hour);
    if (time->minute < 0 || time->minute > 59)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "datetime: minute %d is outside 0..59", time->minute);
    if (!(time->second >= 0.0 && time->second <= 60.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "datetime: second %g is outside [0, 60]", time->second);
    if (time->hour == 24 && (time->minute != 0 || time->second != 0.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "datetime: hour 24 is only valid as 24:00:00");
    if (!(fabs(time->utc_offset_hours) <= SOLAR_MAX_UTC_OFFSET_H))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "datetime: UTC offset %g h is outside [-18, 18]",
                            time->utc_offset_hours);
    return SUNLIT_OK;
}

sunlit_status sunlit__datetime_in(const sunlit_datetime *given, sunlit_datetime *local,
                                  const char *function)
{
    sunlit_datetime_init(local);
    sunlit_status status = SUNLIT__STRUCT_IN(sunlit_datetime, local, given, function);
    return status == SUNLIT_OK ? validate_fields(local) : status;
}

sunlit_status sunlit_datetime_validate(const sunlit_datetime *time)
{
    sunlit_datetime t;
    return sunlit__datetime_in(time, &t, "sunlit_datetime_validate");
}

double sunlit__julian_day(const sunlit_datetime *time)
{
    /* SPA eq. 4 (Meeus ch. 7): the day's fraction carries the clock and the
     * offset to UT; January and February count as months 13 and 14 of the
     * previous year so the leap day falls at the end of the count. */
    int year = time->year, month = time->month;
    double day = time->day + (time->hour - time->utc_offset_hours +
                              (time->minute + time->second / 60.0) / 60.0) / 24.0;
    int gregorian = is_gregorian_date(time->year, time->month, time->day);
    if (month < 3) {
        month += 12;
        year -= 1;
    }
    /* year + 4716 > 0 over SPA's range, so floor and truncation agree. */
    double jd = floor(365.25 * (year + 4716)) + floor(30.6001 * (month + 1)) + day - 1524.5;
    if (gregorian) {
        int century = year / 100;
        jd += 2 - century + century / 4;
    }
    return jd;
}

sunlit_status sunlit_datetime_to_julian_day(const sunlit_datetime *time, double *jd)
{
    if (!jd)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_datetime_to_julian_day: jd is NULL");
    sunlit_datetime t;
    sunlit_status status = sunlit__datetime_in(time, &t, "sunlit_datetime_to_julian_day");
    if (status != SUNLIT_OK)
        return status;
    *jd = sunlit__julian_day(&t);
    return SUNLIT_OK;
}

/* A loose bracket of the years -2000..6000 in Julian days (JD 0 is
 * -4712-01-01, JD 4e6 falls in the year 6239): it keeps the integer
 * arithmetic below in range; the exact bound is then checked on the year. */
#define SOLAR_JD_MIN 0.0
#define SOLAR_JD_MAX 4.0e6

sunlit_status sunlit_datetime_from_julian_day(double jd, double utc_offset_hours,
                                              sunlit_datetime *out)
{
    sunlit_status checked =
        SUNLIT__STRUCT_CHECK(sunlit_datetime, out, "sunlit_datetime_from_julian_day");
    if (checked != SUNLIT_OK)
        return checked;
    if (!(fabs(utc_offset_hours) <= SOLAR_MAX_UTC_OFFSET_H))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_datetime_from_julian_day: UTC offset %g h is outside "
                            "[-18, 18]", utc_offset_hours);
    double local = jd + utc_offset_hours / 24.0;
    if (!(local >= SOLAR_JD_MIN && local < SOLAR_JD_MAX))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_datetime_from_julian_day: JD %.6f is outside the years "
                            "-2000..6000 of NREL SPA", jd);

    /* Meeus ch. 7, "Calculation of the calendar date from the JD". A double
     * JD near 2.45e6 resolves ~40 microseconds, so the clock is rounded to
     * whole 0.1 ms of the day: 23:29:59.99996 becomes 23:30:00, and no
     * rounding yields a second of 60. */
    double shifted = local + 0.5;
    double whole = floor(shifted);
    double ticks = floor((shifted - whole) * 864e6 + 0.5); /* 0.1 ms per tick */
    if (ticks >= 864e6) {
        ticks -= 864e6;
        whole += 1.0;
    }
    long z = (long)whole;
    long a = z;
    if (z >= 2299161) {
        long alpha = (long)floor((z - 1867216.25) / 36524.25);
        a = z + 1 + alpha - alpha / 4;
    }
    long b = a + 1524;
    long c = (long)floor((b - 122.1) / 365.25);
    long d = (long)floor(365.25 * c);
    long e = (long)floor((b - d) / 30.6001);
    int day = (int)(b - d - (long)floor(30.6001 * e));
    int month = (int)(e < 14 ? e - 1 : e - 13);
    int year = (int)(month > 2 ? c - 4716 : c - 4715);

    if (year < SOLAR_YEAR_MIN || year > SOLAR_YEAR_MAX)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_datetime_from_julian_day: JD %.6f falls in the year %d, "
                            "outside %d..%d of NREL SPA", jd, year, SOLAR_YEAR_MIN,
                            SOLAR_YEAR_MAX);
    long long total = (long long)ticks * 100; /* microseconds */
    sunlit_datetime result;
    sunlit_datetime_init(&result);
    result.year = year;
    result.month = month;
    result.day = day;
    result.hour = (int)(total / 3600000000LL);
    result.minute = (int)(total / 60000000LL % 60);
    result.second = (double)(total % 60000000LL) / 1e6;
    result.utc_offset_hours = utc_offset_hours;
    return SUNLIT__STRUCT_OUT(sunlit_datetime, out, &result, "sunlit_datetime_from_julian_day");
}

/* ---- ISO 8601 --------------------------------------------------------------- */

/* Read exactly `digits` decimal digits at text[*at]; -1 if they are not
 * there. */
static int read_digits(const char *text, size_t *at, int digits)
{
    int value = 0;
    for (int i = 0; i < digits; ++i) {
        char ch = text[*at];
        if (ch < '0' || ch > '9')
            return -1;
        value = value * 10 + (ch - '0');
        ++*at;
    }
    return value;
}

static sunlit_status parse_error(const char *text, size_t at, const char *expected)
{
    char found[16];
    if (text[at] == '\0')
        snprintf(found, sizeof found, "the end");
    else
        snprintf(found, sizeof found, "'%c'", text[at]);
    return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                        "date-time \"%.64s\": at character %zu expected %s, found %s "
                        "(form: 2003-10-17T12:30:30-07:00, 2003-10-17T19:30:30Z)",
                        text, at + 1, expected, found);
}

sunlit_status sunlit_datetime_parse(const char *text, sunlit_datetime *out)
{
    if (!text)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_datetime_parse: text is NULL");
    sunlit_status checked = SUNLIT__STRUCT_CHECK(sunlit_datetime, out, "sunlit_datetime_parse");
    if (checked != SUNLIT_OK)
        return checked;
    size_t at = 0;
    sunlit_datetime t;
    memset(&t, 0, sizeof t);
    t.size = sizeof t;

    int year_sign = 1;
    if (text[at] == '-' || text[at] == '+') {
        year_sign = text[at] == '-' ? -1 : 1;
        ++at;
    }
    int year = read_digits(text, &at, 4);
    if (year < 0)
        return parse_error(text, at, "a 4-digit year");
    t.year = year_sign * year;
    if (text[at] != '-')
        return parse_error(text, at, "'-' after the year");
    ++at;
    if ((t.month = read_digits(text, &at, 2)) < 0)
        return parse_error(text, at, "a 2-digit month");
    if (text[at] != '-')
        return parse_error(text, at, "'-' after the month");
    ++at;
    if ((t.day = read_digits(text, &at, 2)) < 0)
        return parse_error(text, at, "a 2-digit day");
    if (text[at] != 'T' && text[at] != 't' && text[at] != ' ')
        return parse_error(text, at, "'T' and a time of day");
    ++at;
    if ((t.hour = read_digits(text, &at, 2)) < 0)
        return parse_error(text, at, "a 2-digit hour");
    if (text[at] != ':')
        return parse_error(text, at, "':' after the hour");
    ++at;
    if ((t.minute = read_digits(text, &at, 2)) < 0)
        return parse_error(text, at, "2-digit minutes");
    if (text[at] == ':') {
        ++at;
        int whole = read_digits(text, &at, 2);
        if (whole < 0)
            return parse_error(text, at, "2-digit seconds");
        t.second = whole;
        if (text[at] == '.' || text[at] == ',') {
            ++at;
            if (text[at] < '0' || text[at] > '9')
                return parse_error(text, at, "digits of a fraction of a second");
            double scale = 0.1;
            while (text[at] >= '0' && text[at] <= '9') {
                t.second += (text[at] - '0') * scale;
                scale *= 0.1;
                ++at;
            }
        }
    }

    if (text[at] == 'Z' || text[at] == 'z') {
        ++at;
        t.utc_offset_hours = 0.0;
    } else if (text[at] == '+' || text[at] == '-') {
        double sign = text[at] == '-' ? -1.0 : 1.0;
        ++at;
        int hours = read_digits(text, &at, 2);
        if (hours < 0)
            return parse_error(text, at, "2-digit offset hours");
        int minutes = 0;
        if (text[at] == ':') {
            ++at;
            if ((minutes = read_digits(text, &at, 2)) < 0)
                return parse_error(text, at, "2-digit offset minutes");
        } else if (text[at] >= '0' && text[at] <= '9') {
            if ((minutes = read_digits(text, &at, 2)) < 0)
                return parse_error(text, at, "2-digit offset minutes");
        }
        if (minutes > 59)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "date-time \"%.64s\": offset minutes %d are outside 0..59",
                                text, minutes);
        t.utc_offset_hours = sign * (hours + minutes / 60.0);
    } else {
        return parse_error(text, at,
                           "a UTC offset ('Z', '+HH:MM' or '-HH:MM'): a time without one "
                           "is ambiguous");
    }
    if (text[at] != '\0')
        return parse_error(text, at, "the end of the date-time");

    sunlit_status status = validate_fields(&t);
    if (status != SUNLIT_OK) {
        char detail[512];
        snprintf(detail, sizeof detail, "%s", sunlit_last_error());
        return sunlit__fail(status, "date-time \"%.64s\": %s", text, detail);
    }
    return SUNLIT__STRUCT_OUT(sunlit_datetime, out, &t, "sunlit_datetime_parse");
}

sunlit_status sunlit_datetime_format(const sunlit_datetime *time, int second_decimals,
                                     char *buffer, size_t capacity)
{
    if (!buffer || capacity == 0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_datetime_format: buffer is NULL or empty");
    if (second_decimals < 0 || second_decimals > 6)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_datetime_format: second_decimals %d is outside 0..6",
                            second_decimals);
    sunlit_datetime local;
    sunlit_status status = sunlit__datetime_in(time, &local, "sunlit_datetime_format");
    if (status != SUNLIT_OK)
        return status;
    time = &local;

    /* Round the clock to the printed precision, then carry: 59.9996 s
     * printed with 3 decimals is the next minute, which may be the next
     * day, month or year. */
    double unit = pow(10.0, second_decimals);
    long long ticks = (long long)floor(time->second * unit + 0.5);
    long long per_minute = (long long)(60.0 * unit);
    int year = time->year, month = time->month, day = time->day;
    int hour = time->hour, minute = time->minute;
    while (ticks >= per_minute) {
        ticks -= per_minute;
        ++minute;
    }
    if (minute >= 60) {
        minute -= 60;
        ++hour;
    }
    if (hour >= 24) {
        hour -= 24;
        if (++day > sunlit__days_in_month(year, month)) {
            day = 1;
            if (++month > 12) {
                month = 1;
                ++year;
            }
        }
        if (year == 1582 && month == 10 && day == 5)
            day = 15; /* the Julian calendar's last day was followed by the 15th */
    }

    int offset_minutes = (int)floor(fabs(time->utc_offset_hours) * 60.0 + 0.5);
    char zone[32];
    if (offset_minutes == 0)
        snprintf(zone, sizeof zone, "Z");
    else
        snprintf(zone, sizeof zone, "%c%02d:%02d", time->utc_offset_hours < 0 ? '-' : '+',
                 offset_minutes / 60, offset_minutes % 60);

    char seconds[48];
    long long whole = ticks / (long long)unit;
    long long fraction = ticks % (long long)unit;
    if (second_decimals > 0)
        snprintf(seconds, sizeof seconds, "%02lld.%0*lld", whole, second_decimals, fraction);
    else
        snprintf(seconds, sizeof seconds, "%02lld", whole);

    char text[160];
    int length = snprintf(text, sizeof text, "%s%04d-%02d-%02dT%02d:%02d:%s%s",
                          year < 0 ? "-" : "", year < 0 ? -year : year, month, day, hour,
                          minute, seconds, zone);
    if (length < 0 || (size_t)length >= capacity)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_datetime_format: %d bytes needed, buffer holds %zu",
                            length + 1, capacity);
    memcpy(buffer, text, (size_t)length + 1);
    return SUNLIT_OK;
}

void sunlit_datetime_init(sunlit_datetime *value)
{
    if (!value)
        return;
    memset(value, 0, sizeof *value);
    value->size = sizeof *value;
    /* J2000.0: a valid instant, so an initialised datetime passes
     * sunlit_datetime_validate before the caller sets its fields. */
    value->year = 2000;
    value->month = 1;
    value->day = 1;
    value->hour = 12;
}
