/*
 * solar.h — internal interface of the solar module: the NREL SPA tables and
 * the pieces of the algorithm shared between the position, the day events
 * (sunrise, transit, sunset) and the calendar code. Nothing here is exported.
 */
#ifndef SUNLIT__SOLAR_H
#define SUNLIT__SOLAR_H

#include "../core/core.h"

/* One term A cos(B + C tau) of SPA Table A4.2. */
typedef struct sunlit__spa_term {
    double a, b, c;
} sunlit__spa_term;

typedef struct sunlit__spa_series {
    const sunlit__spa_term *terms;
    int count;
} sunlit__spa_series;

/* One row of SPA Table A4.3: multipliers of D, M, M', F, Omega and the
 * amplitudes (0.0001 arc second, b and d per Julian century). */
typedef struct sunlit__spa_nutation_term {
    signed char multiplier[5];
    double psi_a, psi_b, eps_c, eps_d;
} sunlit__spa_nutation_term;

#define SUNLIT__SPA_L_ORDERS 6
#define SUNLIT__SPA_B_ORDERS 2
#define SUNLIT__SPA_R_ORDERS 5
#define SUNLIT__SPA_NUTATION_TERMS 63

extern const sunlit__spa_series sunlit__spa_longitude[SUNLIT__SPA_L_ORDERS];
extern const sunlit__spa_series sunlit__spa_latitude[SUNLIT__SPA_B_ORDERS];
extern const sunlit__spa_series sunlit__spa_radius[SUNLIT__SPA_R_ORDERS];
extern const sunlit__spa_nutation_term sunlit__spa_nutation[SUNLIT__SPA_NUTATION_TERMS];

/* The Sun's apparent geocentric place at one instant (SPA steps 3.1-3.9). */
typedef struct sunlit__spa_geocentric {
    double jd;               /* Julian day, UT */
    double jde;              /* Julian ephemeris day, TT = UT + Delta T */
    double radius_au;        /* Earth-Sun distance R, au (eq. 10 with Table A4.2) */
    double nutation_longitude_deg; /* Delta psi (eq. 20) */
    double obliquity_deg;    /* true obliquity epsilon (eq. 25) */
    double right_ascension_deg; /* alpha, [0, 360) (eq. 30) */
    double declination_deg;  /* delta (eq. 31) */
    double sidereal_time_deg; /* apparent sidereal time at Greenwich nu (eq. 29), [0, 360) */
    double equation_of_time_min; /* SPA appendix A.1, eq. A1-A2 */
} sunlit__spa_geocentric;

/* The geocentric place for the Julian day jd (UT) with TT - UT = delta_t_s.
 * Pure, thread-safe. */
void sunlit__spa_geocentric_at(double jd, double delta_t_s, sunlit__spa_geocentric *out);

/* Reduce an angle in degrees to [0, 360). */
double sunlit__degrees_0_360(double degrees);
/* Reduce an angle in degrees to (-180, 180]. */
double sunlit__degrees_pm180(double degrees);

/* Validation of parameters shared by the public entry points; SUNLIT_OK or
 * SUNLIT_ERROR_INVALID_ARGUMENT with a message naming `function`. */
sunlit_status sunlit__solar_params_check(const sunlit_solar_params *params,
                                         const char *function);

/* A caller's params (NULL: the defaults) into *local, its size field
 * checked (core.h's size rule) and then its values. */
sunlit_status sunlit__solar_params_in(const sunlit_solar_params *given,
                                      sunlit_solar_params *local, const char *function);

/* A caller's datetime (required) into *local, its size field checked and
 * then its fields (sunlit_datetime_validate's rules). */
sunlit_status sunlit__datetime_in(const sunlit_datetime *given, sunlit_datetime *local,
                                  const char *function);

/* Calendar: 1 if the (astronomical) year is a leap year in the calendar SPA
 * uses for it (Julian before 1582, Gregorian after); days in a month. */
int sunlit__days_in_month(int year, int month);

/* Julian day (UT) of a validated civil time; SPA eq. 4 with the Gregorian
 * correction for dates from 1582-10-15. */
double sunlit__julian_day(const sunlit_datetime *time);

#endif
