/*
 * sunlit_solar.h — sun position, civil time, places and time zones (modules
 * solar and tz): the sun's direction for a place and an instant (NREL's
 * Solar Position Algorithm, Reda & Andreas 2004), sunrise, transit and
 * sunset, civil date-times parsed and converted, a table of places, and the
 * local time of an IANA time zone read from the system's tz database.
 *
 * Ownership: plain data in the caller's structs; strings the library
 * returns are static.
 *
 * Units: angles in degrees (latitude north positive, longitude east
 * positive, azimuth from north towards east), offsets from UTC in hours,
 * times as civil date-times, Julian days or Unix seconds as each name says.
 */
#ifndef SUNLIT_SOLAR_H
#define SUNLIT_SOLAR_H

#include "sunlit_core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- sun position, civil time and places (module solar) ------------------ */

/* A civil instant: the local date and clock time and the offset of that
 * clock from UTC (local = UTC + utc_offset_hours; Denver in winter is -7).
 * Years are astronomical (year 0 is 1 BC). Dates from 1582-10-15 are
 * Gregorian and earlier ones Julian, as in SPA (Reda & Andreas 2004, eq. 4);
 * 1582-10-05 to 1582-10-14 do not exist. Valid fields: year -2000..6000 (the
 * range SPA supports), month 1..12, day 1..length of the month (leap years
 * included), hour 0..24 (24 only as 24:00:00), minute 0..59, second in
 * [0, 60] (60 is a leap second, counted as the next minute's start),
 * |utc_offset_hours| <= 18. */
typedef struct sunlit_datetime {
    size_t size; /* sizeof(sunlit_datetime), set by its _init */
    int year, month, day;
    int hour, minute;
    double second;
    double utc_offset_hours;
} sunlit_datetime;

/* Set size and the instant 2000-01-01T12:00:00Z (J2000.0), a valid one;
 * call it before filling or receiving a datetime. */
SUNLIT_API void sunlit_datetime_init(sunlit_datetime *value);

/* SUNLIT_OK if every field is in range, else SUNLIT_ERROR_INVALID_ARGUMENT
 * with a message naming the field. Thread-safe. */
SUNLIT_API sunlit_status sunlit_datetime_validate(const sunlit_datetime *time);

/* The Julian day (UT, days since -4712-01-01 12:00 UT) of a civil instant:
 * SPA eq. 4. *jd is untouched on failure. Thread-safe. */
SUNLIT_API sunlit_status sunlit_datetime_to_julian_day(const sunlit_datetime *time,
                                                       double *jd);

/* The inverse: the civil instant of Julian day jd (UT) on a clock at
 * utc_offset_hours (Meeus, Astronomical Algorithms, 2nd ed., ch. 7). The
 * second is in [0, 60), rounded to 0.1 ms (a double JD resolves ~40 us).
 * jd must give a year in -2000..6000. Thread-safe. */
SUNLIT_API sunlit_status sunlit_datetime_from_julian_day(double jd, double utc_offset_hours,
                                                         sunlit_datetime *out);

/* Parse an ISO 8601 extended date-time with an explicit offset:
 * "2003-10-17T12:30:30-07:00", "2003-10-17T19:30:30Z", "...+05:30",
 * "...+0530", "...+05", seconds optional ("2003-10-17T12:30Z"), with an
 * optional fraction ("12:30:30.25"; '.' or ','). 't' or a space may replace
 * 'T', 'z' may replace 'Z'. A string without an offset is refused, since the
 * instant would be ambiguous. On failure SUNLIT_ERROR_INVALID_ARGUMENT with
 * a message giving the character offset and what was expected; *out is
 * untouched. Thread-safe. */
SUNLIT_API sunlit_status sunlit_datetime_parse(const char *text, sunlit_datetime *out);

/* Write `time` as ISO 8601 ("2003-10-17T12:30:30-07:00"), the second with
 * `second_decimals` (0..6) decimals, rounded with the carry into minutes,
 * hours and days. capacity of 40 bytes always suffices; a smaller buffer
 * that cannot hold the text gives SUNLIT_ERROR_INVALID_ARGUMENT. */
SUNLIT_API sunlit_status sunlit_datetime_format(const sunlit_datetime *time,
                                                int second_decimals, char *buffer,
                                                size_t capacity);

/* Where and under which air the sun is seen (NREL SPA inputs). */
typedef struct sunlit_solar_params {
    size_t size; /* sizeof(sunlit_solar_params), set by its _init */
    double latitude_deg;   /* geodetic, north positive, [-90, 90] */
    double longitude_deg;  /* east positive, [-180, 180] */
    double elevation_m;    /* above sea level, >= -6500000 (SPA's bound) */
    double pressure_mbar;  /* annual mean local pressure, (0, 5000], for refraction */
    double temperature_c;  /* annual mean local temperature, (-273, 6000] */
    /* TT - UT in seconds (SPA's Delta T), |delta_t_s| <= 8000. 69 s fits
     * 2020-2026 (IERS; 63.8 s in 2000, 29 s in 1950, -2.7 s in 1900). Only
     * the ephemeris is evaluated at TT, so an error of 1 s here moves the
     * sun by ~0.00001 deg; an error of 1 s in the clock (UT) by up to
     * 0.004 deg. */
    double delta_t_s;
    /* UT1 - UTC in seconds, (-1, 1) (IERS Bulletin A; 0 when unknown). */
    double delta_ut1_s;
    /* Refraction at the horizon, degrees, |value| <= 5: with the sun's
     * radius it sets the elevation below which no refraction is applied and
     * the rise/set altitude (SPA eq. 42 and A.2). */
    double atmos_refraction_deg;
} sunlit_solar_params;

/* Defaults: latitude, longitude, elevation 0; 1013.25 mbar; 15 C; Delta T
 * 69 s; Delta UT1 0; refraction 0.5667 deg (SPA's values). */
SUNLIT_API void sunlit_solar_params_init(sunlit_solar_params *params);

/* The sun seen by the observer (SPA section 3). Angles in degrees. */
typedef struct sunlit_sun_position {
    size_t size; /* sizeof(sunlit_sun_position), set by its _init */
    /* Topocentric zenith angle with atmospheric refraction, [0, 180]
     * (SPA eq. 44). */
    double zenith_deg;
    /* Topocentric azimuth from north towards east, [0, 360) (SPA eq. 46),
     * the convention of an unrotated panorama (+Y north, +X east). With the
     * sun exactly at the zenith or the observer exactly at a pole the
     * direction is degenerate; the value is then still defined (atan2 of the
     * terms, 180 when both vanish), never NaN. */
    double azimuth_deg;
    double elevation_deg;            /* 90 - zenith_deg, refraction included */
    double elevation_unrefracted_deg; /* e0, topocentric, no refraction (eq. 41) */
    double refraction_deg;           /* Delta e (eq. 42), 0 below the horizon */
    /* Topocentric right ascension [0, 360), declination and local hour angle
     * (-180, 180], west of the meridian positive (eq. 38-40). */
    double right_ascension_deg;
    double declination_deg;
    double hour_angle_deg;
    /* Geocentric values (eq. 30-31), for checks against almanacs. */
    double geocentric_right_ascension_deg;
    double geocentric_declination_deg;
    /* Apparent solar time minus mean solar time, minutes, [-20, 20]
     * (SPA appendix A.1). */
    double equation_of_time_min;
    double earth_sun_distance_au;    /* R (eq. 10) */
    double julian_day;               /* UT, of the instant computed */
} sunlit_sun_position;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_sun_position_init(sunlit_sun_position *value);

/* The sun's position at a civil instant for the observer in params (NULL:
 * the defaults, i.e. 0 N 0 E at sea level). NREL SPA (Reda & Andreas 2004,
 * NREL/TP-560-34302, rev. 2008), uncertainty +-0.0003 deg for years -2000 to
 * 6000. Invalid fields give SUNLIT_ERROR_INVALID_ARGUMENT naming the field;
 * *out is untouched. Pure, thread-safe; about 9 microseconds a call. */
SUNLIT_API sunlit_status sunlit_sun_position_compute(const sunlit_solar_params *params,
                                                     const sunlit_datetime *time,
                                                     sunlit_sun_position *out);

/* The same at Julian day jd (UT): for sweeps and fits over time. jd must lie
 * in years -2000..6000. */
SUNLIT_API sunlit_status sunlit_sun_position_at_julian_day(const sunlit_solar_params *params,
                                                           double jd,
                                                           sunlit_sun_position *out);

/* Angle of incidence (degrees, [0, 180]) of the sun's rays on a plane tilted
 * slope_deg from the horizontal whose downhill direction faces
 * surface_azimuth_deg (from north towards east): SPA eq. 47 with its
 * azimuth rotation gamma = surface_azimuth_deg - 180. Pure, thread-safe. */
SUNLIT_API double sunlit_sun_incidence_deg(const sunlit_sun_position *position,
                                           double slope_deg, double surface_azimuth_deg);

typedef enum sunlit_sun_day_kind {
    SUNLIT_SUN_DAY_NORMAL = 0,      /* the sun rises and sets */
    SUNLIT_SUN_DAY_POLAR_DAY = 1,   /* it stays above the rise/set altitude */
    SUNLIT_SUN_DAY_POLAR_NIGHT = 2  /* it stays below it */
} sunlit_sun_day_kind;

/* Sunrise, transit and sunset of one local date (SPA appendix A.2). Times
 * are fractional hours of the local clock (the date's utc_offset_hours) in
 * [0, 24), each the event that falls within that local date (SPA itself
 * keeps events within the UT date, which differs for clocks far from UT;
 * the two agree for the report's example). Rise
 * and set are for the sun's upper limb at the altitude -(0.26667 +
 * atmos_refraction_deg), uncertainty about +-30 s (SPA A.2). */
typedef struct sunlit_sun_day {
    size_t size; /* sizeof(sunlit_sun_day), set by its _init */
    sunlit_sun_day_kind kind;
    double sunrise_hours;          /* -1 unless kind is SUNLIT_SUN_DAY_NORMAL */
    double transit_hours;          /* always defined: the sun's upper culmination */
    double sunset_hours;           /* -1 unless kind is SUNLIT_SUN_DAY_NORMAL */
    double transit_elevation_deg;  /* at transit, geocentric, no refraction (SPA A.2) */
    double equation_of_time_min;   /* at 0 h UT of the date */
} sunlit_sun_day;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_sun_day_init(sunlit_sun_day *value);

/* Compute the day's events for the date (year, month, day, utc_offset_hours
 * of `date`; its clock fields are checked but otherwise ignored). params
 * NULL: the defaults. Pure, thread-safe. */
SUNLIT_API sunlit_status sunlit_sun_day_compute(const sunlit_solar_params *params,
                                                const sunlit_datetime *date,
                                                sunlit_sun_day *out);

/* "normal", "polar_day", "polar_night"; static storage. */
SUNLIT_API const char *sunlit_sun_day_kind_name(sunlit_sun_day_kind kind);

/* A named place of the built-in table (city centres; see docs/solar.md). */
typedef struct sunlit_location {
    size_t size; /* sizeof(sunlit_location), set by its _init */
    const char *name;       /* "Washington, D.C."; static storage */
    const char *country;    /* "United States"; static storage */
    double latitude_deg;    /* north positive */
    double longitude_deg;   /* east positive */
    double elevation_m;     /* above sea level */
    double utc_offset_hours; /* standard time (no daylight saving) */
    /* Fields appended after the first release. */
    /* IANA tz database zone name ("Europe/Berlin"), static storage: with
     * sunlit_time_zone_localize it gives the place's clock with its
     * daylight saving rules. */
    const char *time_zone;
} sunlit_location;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_location_init(sunlit_location *value);

/* Number of places in the table. Thread-safe. */
SUNLIT_API int sunlit_location_count(void);

/* Copy place `index` (0 .. count-1) to *out. Thread-safe. */
SUNLIT_API sunlit_status sunlit_location_get(int index, sunlit_location *out);

/* Find a place by name, ignoring case, spaces and punctuation
 * ("washington dc" finds "Washington, D.C."). SUNLIT_ERROR_INVALID_ARGUMENT
 * naming the string when nothing matches. Thread-safe. */
SUNLIT_API sunlit_status sunlit_location_find(const char *name, sunlit_location *out);

/* ---- time zones (module tz) ----
 *
 * Local clock time in an IANA time zone, read from the system's tz
 * database: the TZif files (RFC 8536; versions 1 to 4, 64-bit data and the
 * POSIX TZ rule of the footer for instants after the last transition) in
 * /usr/share/zoneinfo (Debian's tzdata), or in the directory named by the
 * environment variable TZDIR when it is set. The process-wide TZ variable
 * is neither read nor changed, so these calls are thread-safe; each call
 * reads the zone's file (a few kB, about 6 microseconds) and keeps nothing.
 * TZDIR is read with getenv(): do not change it while other threads call. */

#define SUNLIT_TIME_ZONE_ABBREVIATION_SIZE 16

/* How a local clock time maps to instants. Values are pinned. */
typedef enum sunlit_local_time_kind {
    SUNLIT_LOCAL_TIME_UNIQUE = 0,   /* one instant */
    /* The clock went back over it (autumn): two instants; the first, the
     * offset before the transition, is taken (Python's zoneinfo, fold=0). */
    SUNLIT_LOCAL_TIME_REPEATED = 1,
    /* The clock jumped over it (spring): no instant; it is read with the
     * offset before the gap (Python's zoneinfo, fold=0). */
    SUNLIT_LOCAL_TIME_SKIPPED = 2
} sunlit_local_time_kind;

typedef struct sunlit_time_zone_offset {
    size_t size; /* sizeof(sunlit_time_zone_offset), set by its _init */
    double utc_offset_hours;        /* local = UTC + offset; Berlin in June +2 */
    int is_dst;                     /* 1 during daylight saving time */
    char abbreviation[SUNLIT_TIME_ZONE_ABBREVIATION_SIZE]; /* "CEST", "+0530" */
    sunlit_local_time_kind kind;    /* UNIQUE for sunlit_time_zone_offset_at */
} sunlit_time_zone_offset;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_time_zone_offset_init(sunlit_time_zone_offset *value);

/* The offset of zone `zone` ("Europe/Berlin") at the instant unix_seconds
 * (seconds since 1970-01-01T00:00Z, leap seconds not counted).
 * SUNLIT_ERROR_INVALID_ARGUMENT for a name that is not a zone (or has no
 * file), SUNLIT_ERROR_IO for a damaged file. Thread-safe. */
SUNLIT_API sunlit_status sunlit_time_zone_offset_at(const char *zone, double unix_seconds,
                                                    sunlit_time_zone_offset *out);

/* Read the date and clock fields of *time as local time in `zone` and set
 * time->utc_offset_hours to the offset in effect there (its input value is
 * ignored); *out (may be NULL) receives the offset, abbreviation and kind.
 * Dates are read as proleptic Gregorian. Thread-safe. */
SUNLIT_API sunlit_status sunlit_time_zone_localize(const char *zone, sunlit_datetime *time,
                                                   sunlit_time_zone_offset *out);

#ifdef __cplusplus
}
#endif

#endif /* SUNLIT_SOLAR_H */
