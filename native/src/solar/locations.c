/*
 * locations.c — a table of named places for the sun position: city
 * centres on every continent, polar stations included for the polar day
 * and night.
 *
 * Coordinates are city-centre values as published by public gazetteers
 * (GeoNames, the national mapping agencies' figures quoted in
 * encyclopaedias), rounded to 0.01 deg (about 1 km, i.e. about 0.01 deg of
 * sun position and 2-3 s of sunrise); elevations are representative of the
 * centre, to some 10-20 m. Golden, Colorado is NREL's Solar Radiation
 * Research Laboratory with the coordinates and elevation the SPA report's
 * example gives (39.742476 N, 105.1786 W, 1830.14 m). UTC offsets
 * are standard time, without daylight saving; McMurdo and the South Pole
 * keep New Zealand time. Names are plain ASCII so that lookups need no
 * Unicode folding; aliases (separated by '|') take other common spellings.
 */
#include "solar.h"

#include <ctype.h>
#include <string.h>

typedef struct place {
    sunlit_location location;
    const char *aliases;
} place;

#define PLACE(name, country, lat, lon, elevation, offset, zone, aliases) \
    {{sizeof(sunlit_location), name, country, lat, lon, elevation, offset, zone}, aliases}

static const place places[] = {
    /* North America */
    PLACE("Washington, D.C.", "United States", 38.90, -77.04, 22.0, -5.0, "America/New_York",
          "washington|washingtondc|dc"),
    PLACE("New York", "United States", 40.71, -74.01, 10.0, -5.0, "America/New_York", "newyorkcity|nyc"),
    PLACE("Chicago", "United States", 41.88, -87.63, 181.0, -6.0, "America/Chicago", ""),
    PLACE("Golden, Colorado (NREL)", "United States", 39.742476, -105.1786, 1830.14, -7.0, "America/Denver",
          "golden|goldenco|goldencolorado|nrel"),
    PLACE("Los Angeles", "United States", 34.05, -118.24, 89.0, -8.0, "America/Los_Angeles", "la"),
    PLACE("Anchorage", "United States", 61.22, -149.90, 31.0, -9.0, "America/Anchorage", ""),
    PLACE("Honolulu", "United States", 21.31, -157.86, 6.0, -10.0, "Pacific/Honolulu", ""),
    PLACE("Toronto", "Canada", 43.65, -79.38, 76.0, -5.0, "America/Toronto", ""),
    PLACE("Vancouver", "Canada", 49.28, -123.12, 70.0, -8.0, "America/Vancouver", ""),
    PLACE("Alert", "Canada", 82.50, -62.35, 30.0, -5.0, "America/Iqaluit", "alertnunavut"),
    PLACE("Mexico City", "Mexico", 19.43, -99.13, 2240.0, -6.0, "America/Mexico_City", "ciudaddemexico|cdmx"),
    /* South America */
    PLACE("Bogota", "Colombia", 4.71, -74.07, 2640.0, -5.0, "America/Bogota", ""),
    PLACE("Quito", "Ecuador", -0.18, -78.47, 2850.0, -5.0, "America/Guayaquil", ""),
    PLACE("Lima", "Peru", -12.05, -77.04, 154.0, -5.0, "America/Lima", ""),
    PLACE("Sao Paulo", "Brazil", -23.55, -46.63, 760.0, -3.0, "America/Sao_Paulo", ""),
    PLACE("Rio de Janeiro", "Brazil", -22.91, -43.17, 5.0, -3.0, "America/Sao_Paulo", "rio"),
    PLACE("Santiago", "Chile", -33.45, -70.67, 570.0, -4.0, "America/Santiago", "santiagodechile"),
    PLACE("Buenos Aires", "Argentina", -34.60, -58.38, 25.0, -3.0, "America/Argentina/Buenos_Aires", ""),
    PLACE("Ushuaia", "Argentina", -54.80, -68.30, 20.0, -3.0, "America/Argentina/Ushuaia", ""),
    /* Europe */
    PLACE("Reykjavik", "Iceland", 64.15, -21.94, 15.0, 0.0, "Atlantic/Reykjavik", ""),
    PLACE("London", "United Kingdom", 51.51, -0.13, 11.0, 0.0, "Europe/London", ""),
    PLACE("Paris", "France", 48.86, 2.35, 35.0, 1.0, "Europe/Paris", ""),
    PLACE("Madrid", "Spain", 40.42, -3.70, 657.0, 1.0, "Europe/Madrid", ""),
    PLACE("Rome", "Italy", 41.90, 12.50, 21.0, 1.0, "Europe/Rome", "roma"),
    PLACE("Berlin", "Germany", 52.52, 13.40, 34.0, 1.0, "Europe/Berlin", ""),
    PLACE("Oslo", "Norway", 59.91, 10.75, 23.0, 1.0, "Europe/Oslo", ""),
    PLACE("Tromso", "Norway", 69.65, 18.96, 10.0, 1.0, "Europe/Oslo", ""),
    PLACE("Longyearbyen", "Norway (Svalbard)", 78.22, 15.65, 20.0, 1.0, "Arctic/Longyearbyen", "svalbard"),
    PLACE("Athens", "Greece", 37.98, 23.73, 70.0, 2.0, "Europe/Athens", ""),
    PLACE("Kyiv", "Ukraine", 50.45, 30.52, 179.0, 2.0, "Europe/Kyiv", "kiev"),
    PLACE("Istanbul", "Turkey", 41.01, 28.98, 40.0, 3.0, "Europe/Istanbul", ""),
    PLACE("Moscow", "Russia", 55.76, 37.62, 156.0, 3.0, "Europe/Moscow", "moskva"),
    /* Africa */
    PLACE("Cairo", "Egypt", 30.04, 31.24, 23.0, 2.0, "Africa/Cairo", ""),
    PLACE("Dakar", "Senegal", 14.69, -17.44, 22.0, 0.0, "Africa/Dakar", ""),
    PLACE("Lagos", "Nigeria", 6.52, 3.38, 41.0, 1.0, "Africa/Lagos", ""),
    PLACE("Addis Ababa", "Ethiopia", 9.03, 38.74, 2355.0, 3.0, "Africa/Addis_Ababa", ""),
    PLACE("Nairobi", "Kenya", -1.29, 36.82, 1795.0, 3.0, "Africa/Nairobi", ""),
    PLACE("Kinshasa", "DR Congo", -4.44, 15.27, 240.0, 1.0, "Africa/Kinshasa", ""),
    PLACE("Johannesburg", "South Africa", -26.20, 28.05, 1753.0, 2.0, "Africa/Johannesburg", ""),
    PLACE("Cape Town", "South Africa", -33.92, 18.42, 15.0, 2.0, "Africa/Johannesburg", "kaapstad"),
    /* Asia */
    PLACE("Tehran", "Iran", 35.69, 51.39, 1190.0, 3.5, "Asia/Tehran", ""),
    PLACE("Dubai", "United Arab Emirates", 25.20, 55.27, 16.0, 4.0, "Asia/Dubai", ""),
    PLACE("Mumbai", "India", 19.08, 72.88, 14.0, 5.5, "Asia/Kolkata", "bombay"),
    PLACE("New Delhi", "India", 28.61, 77.21, 216.0, 5.5, "Asia/Kolkata", "delhi"),
    PLACE("Kathmandu", "Nepal", 27.72, 85.32, 1400.0, 5.75, "Asia/Kathmandu", ""),
    PLACE("Bangkok", "Thailand", 13.76, 100.50, 2.0, 7.0, "Asia/Bangkok", ""),
    PLACE("Jakarta", "Indonesia", -6.21, 106.85, 8.0, 7.0, "Asia/Jakarta", ""),
    PLACE("Singapore", "Singapore", 1.35, 103.82, 15.0, 8.0, "Asia/Singapore", ""),
    PLACE("Beijing", "China", 39.90, 116.41, 44.0, 8.0, "Asia/Shanghai", "peking"),
    PLACE("Hong Kong", "China", 22.32, 114.17, 10.0, 8.0, "Asia/Hong_Kong", ""),
    PLACE("Ulaanbaatar", "Mongolia", 47.92, 106.92, 1350.0, 8.0, "Asia/Ulaanbaatar", "ulanbator"),
    PLACE("Seoul", "South Korea", 37.57, 126.98, 38.0, 9.0, "Asia/Seoul", ""),
    PLACE("Tokyo", "Japan", 35.68, 139.69, 40.0, 9.0, "Asia/Tokyo", ""),
    /* Oceania */
    PLACE("Perth", "Australia", -31.95, 115.86, 20.0, 8.0, "Australia/Perth", ""),
    PLACE("Sydney", "Australia", -33.87, 151.21, 20.0, 10.0, "Australia/Sydney", ""),
    PLACE("Melbourne", "Australia", -37.81, 144.96, 31.0, 10.0, "Australia/Melbourne", ""),
    PLACE("Auckland", "New Zealand", -36.85, 174.76, 20.0, 12.0, "Pacific/Auckland", ""),
    /* Antarctica */
    PLACE("McMurdo Station", "Antarctica", -77.85, 166.67, 10.0, 12.0, "Antarctica/McMurdo", "mcmurdo"),
    PLACE("Amundsen-Scott South Pole Station", "Antarctica", -90.00, 0.00, 2835.0, 12.0, "Antarctica/South_Pole",
          "southpole|amundsenscott"),
};

#define PLACE_COUNT ((int)(sizeof places / sizeof places[0]))

int sunlit_location_count(void)
{
    return PLACE_COUNT;
}

sunlit_status sunlit_location_get(int index, sunlit_location *out)
{
    sunlit_status status = SUNLIT__STRUCT_CHECK(sunlit_location, out, "sunlit_location_get");
    if (status != SUNLIT_OK)
        return status;
    if (index < 0 || index >= PLACE_COUNT)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_location_get: index %d is outside 0..%d", index,
                            PLACE_COUNT - 1);
    return SUNLIT__STRUCT_OUT(sunlit_location, out, &places[index].location,
                              "sunlit_location_get");
}

/* Lower-case letters and digits only, at most capacity - 1 of them; bytes
 * >= 0x80 (UTF-8) are kept as they are. Returns 0 if the key was cut. */
static int normalize(const char *text, size_t length, char *key, size_t capacity)
{
    size_t n = 0;
    for (size_t i = 0; i < length && text[i]; ++i) {
        unsigned char ch = (unsigned char)text[i];
        if (ch >= 0x80 || isalnum(ch)) {
            if (n + 1 >= capacity)
                return 0;
            key[n++] = (char)(ch < 0x80 ? tolower(ch) : ch);
        }
    }
    key[n] = '\0';
    return 1;
}

static int place_matches(const place *p, const char *key)
{
    char candidate[96];
    if (normalize(p->location.name, strlen(p->location.name), candidate, sizeof candidate) &&
        !strcmp(candidate, key))
        return 1;
    const char *alias = p->aliases;
    while (*alias) {
        const char *end = strchr(alias, '|');
        size_t length = end ? (size_t)(end - alias) : strlen(alias);
        if (normalize(alias, length, candidate, sizeof candidate) && !strcmp(candidate, key))
            return 1;
        alias += length;
        if (*alias == '|')
            ++alias;
    }
    return 0;
}

sunlit_status sunlit_location_find(const char *name, sunlit_location *out)
{
    if (!name)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_location_find: name is NULL");
    sunlit_status status = SUNLIT__STRUCT_CHECK(sunlit_location, out, "sunlit_location_find");
    if (status != SUNLIT_OK)
        return status;
    char key[96];
    if (!normalize(name, strlen(name), key, sizeof key) || key[0] == '\0')
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "location \"%.64s\": expected a place name of 1 to 95 letters "
                            "or digits", name);
    for (int i = 0; i < PLACE_COUNT; ++i)
        if (place_matches(&places[i], key)) {
            return SUNLIT__STRUCT_OUT(sunlit_location, out, &places[i].location,
                                      "sunlit_location_find");
        }
    return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                        "location \"%.64s\" is not in the table of %d places (sunlit sunpos "
                        "--list-locations lists them)", name, PLACE_COUNT);
}

void sunlit_location_init(sunlit_location *value)
{
    if (!value)
        return;
    memset(value, 0, sizeof *value);
    value->size = sizeof *value;
}
