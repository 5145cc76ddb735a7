/*
 * equirect.c — equirectangular geometry in Blender's convention (Cycles
 * kernel/geom: direction_to_equirectangular / equirectangular_to_direction
 * with the default range), luminance, and horizontal illuminance.
 */
#include "image.h"

void sunlit_equirect_direction(double u, double v, double dir[3])
{
    double phi = 2.0 * SUNLIT__PI * (0.5 - u); /* +X at u = 0.5, -Y as u grows */
    double elevation = SUNLIT__PI * (0.5 - v); /* v = 0 is the zenith */
    double c = cos(elevation);
    dir[0] = c * cos(phi);
    dir[1] = c * sin(phi);
    dir[2] = sin(elevation);
}

void sunlit_equirect_uv(const double dir[3], double *u, double *v)
{
    double horizontal = hypot(dir[0], dir[1]);
    double phi = (dir[0] == 0.0 && dir[1] == 0.0) ? 0.0 : atan2(dir[1], dir[0]);
    double elevation = (horizontal == 0.0 && dir[2] == 0.0) ? 0.0 : atan2(dir[2], horizontal);
    double uu = 0.5 - phi / (2.0 * SUNLIT__PI);
    if (uu >= 1.0)
        uu -= 1.0;
    if (uu < 0.0)
        uu += 1.0;
    *u = uu;
    *v = 0.5 - elevation / SUNLIT__PI;
}

double sunlit_equirect_pixel_solid_angle(int width, int height, int row)
{
    if (width <= 0 || height <= 0 || row < 0 || row >= height)
        return 0.0;
    double top = sunlit__row_top_elevation(height, row);
    double bottom = sunlit__row_top_elevation(height, row + 1);
    return 2.0 * SUNLIT__PI / width * (sin(top) - sin(bottom));
}

double sunlit__pixel_projected_solid_angle_h(int width, int height, int row)
{
    if (width <= 0 || height <= 0 || row < 0 || row >= height)
        return 0.0;
    double top = sunlit__row_top_elevation(height, row);
    double bottom = sunlit__row_top_elevation(height, row + 1);
    if (top <= 0.0)
        return 0.0;
    if (bottom < 0.0)
        bottom = 0.0;
    double st = sin(top), sb = sin(bottom);
    return SUNLIT__PI / width * (st * st - sb * sb);
}

void sunlit_direction_to_elevation_azimuth(const double dir[3], double *elevation_deg,
                                           double *azimuth_deg)
{
    double horizontal = hypot(dir[0], dir[1]);
    double e = atan2(dir[2], horizontal) / SUNLIT__DEG;
    /* Azimuth from north (+Y) towards east (+X), the SPA convention; at the
     * zenith it is undefined and reported as 0. */
    double a = horizontal > 0.0 ? atan2(dir[0], dir[1]) / SUNLIT__DEG : 0.0;
    if (a < 0.0)
        a += 360.0;
    if (a >= 360.0)
        a -= 360.0;
    if (elevation_deg)
        *elevation_deg = e;
    if (azimuth_deg)
        *azimuth_deg = a;
}

void sunlit_elevation_azimuth_to_direction(double elevation_deg, double azimuth_deg,
                                           double dir[3])
{
    double e = elevation_deg * SUNLIT__DEG, a = azimuth_deg * SUNLIT__DEG;
    dir[0] = cos(e) * sin(a);
    dir[1] = cos(e) * cos(a);
    dir[2] = sin(e);
}

double sunlit_luminance(const float rgb[3])
{
    return sunlit__luminance_f(rgb);
}

sunlit_status sunlit_image_horizontal_illuminance(const sunlit_image *map, double *lux)
{
    if (!map || !lux)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_image_horizontal_illuminance: NULL argument");
    double sum = 0.0;
    int rows = sunlit__upper_rows(map->height);
    for (int row = 0; row < rows; ++row) {
        double row_sum = 0.0;
        if (map->stats_valid) {
            /* The same sum in the same order, gathered by the loader. */
            row_sum = map->stats.rows[row].sum;
        } else {
            const float *p = map->rgb + (size_t)row * map->width * 3;
            for (int x = 0; x < map->width; ++x, p += 3) {
                double y = sunlit__valid_luminance(p);
                if (y > 0.0)
                    row_sum += y;
            }
        }
        sum += row_sum * sunlit__pixel_projected_solid_angle_h(map->width, map->height, row);
    }
    *lux = sum * map->nits_per_unit;
    return SUNLIT_OK;
}
