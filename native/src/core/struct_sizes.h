/*
 * struct_sizes.h — the minimum size field the library accepts for each
 * public struct (core.h's size rule; docs/api.md). Release 0.2 gave every
 * struct its size field and is the one renumbering of the 0.x series, so
 * each minimum is the struct's size in 0.2. From here on fields are only
 * appended: when one is, this line keeps the struct's 0.2 size by naming
 * the first appended field, e.g.
 *   #define SUNLIT__MIN_SIZE_sunlit_x SUNLIT__SIZE_BEFORE(sunlit_x, first_new_field)
 * (the offset of the first new field rounded up to the struct's alignment:
 * the padding that ended the old struct may now hold the new field).
 * A new struct gets its own line (its first release's size).
 */
#ifndef SUNLIT_STRUCT_SIZES_H
#define SUNLIT_STRUCT_SIZES_H

#include "sunlit.h"

#include <stddef.h>

#define SUNLIT__SIZE_BEFORE(T, field) \
    ((offsetof(T, field) + _Alignof(T) - 1) / _Alignof(T) * _Alignof(T))

#define SUNLIT__MIN_SIZE_sunlit_image_file_info sizeof(sunlit_image_file_info)
#define SUNLIT__MIN_SIZE_sunlit_detect_params sizeof(sunlit_detect_params)
#define SUNLIT__MIN_SIZE_sunlit_source sizeof(sunlit_source)
#define SUNLIT__MIN_SIZE_sunlit_analysis sizeof(sunlit_analysis)
#define SUNLIT__MIN_SIZE_sunlit_daylight sizeof(sunlit_daylight)
#define SUNLIT__MIN_SIZE_sunlit_sky_render_params sizeof(sunlit_sky_render_params)
#define SUNLIT__MIN_SIZE_sunlit_sky_render_info sizeof(sunlit_sky_render_info)
#define SUNLIT__MIN_SIZE_sunlit_brdf_model_params sizeof(sunlit_brdf_model_params)
#define SUNLIT__MIN_SIZE_sunlit_datetime sizeof(sunlit_datetime)
#define SUNLIT__MIN_SIZE_sunlit_solar_params sizeof(sunlit_solar_params)
#define SUNLIT__MIN_SIZE_sunlit_sun_position sizeof(sunlit_sun_position)
#define SUNLIT__MIN_SIZE_sunlit_sun_day sizeof(sunlit_sun_day)
#define SUNLIT__MIN_SIZE_sunlit_location sizeof(sunlit_location)
#define SUNLIT__MIN_SIZE_sunlit_time_zone_offset sizeof(sunlit_time_zone_offset)
#define SUNLIT__MIN_SIZE_sunlit_scene_class sizeof(sunlit_scene_class)
#define SUNLIT__MIN_SIZE_sunlit_compensation_params SUNLIT__SIZE_BEFORE(sunlit_compensation_params, force)
#define SUNLIT__MIN_SIZE_sunlit_compensation SUNLIT__SIZE_BEFORE(sunlit_compensation, scene_kind)
#define SUNLIT__MIN_SIZE_sunlit_sun_fit_params sizeof(sunlit_sun_fit_params)
#define SUNLIT__MIN_SIZE_sunlit_sun_fit sizeof(sunlit_sun_fit)
#define SUNLIT__MIN_SIZE_sunlit_sky_type_fit sizeof(sunlit_sky_type_fit)
#define SUNLIT__MIN_SIZE_sunlit_sky_pixel sizeof(sunlit_sky_pixel)
#define SUNLIT__MIN_SIZE_sunlit_reconstruction_params SUNLIT__SIZE_BEFORE(sunlit_reconstruction_params, force)
#define SUNLIT__MIN_SIZE_sunlit_reconstruction SUNLIT__SIZE_BEFORE(sunlit_reconstruction, scene_kind)
#define SUNLIT__MIN_SIZE_sunlit_environment_params \
    SUNLIT__SIZE_BEFORE(sunlit_environment_params, interpolation)
#define SUNLIT__MIN_SIZE_sunlit_environment_info sizeof(sunlit_environment_info)
#define SUNLIT__MIN_SIZE_sunlit_environment_light sizeof(sunlit_environment_light)
#define SUNLIT__MIN_SIZE_sunlit_device_params sizeof(sunlit_device_params)
#define SUNLIT__MIN_SIZE_sunlit_material_params SUNLIT__SIZE_BEFORE(sunlit_material_params, color_input)
#define SUNLIT__MIN_SIZE_sunlit_material_sample sizeof(sunlit_material_sample)
#define SUNLIT__MIN_SIZE_sunlit_mesh_params SUNLIT__SIZE_BEFORE(sunlit_mesh_params, attribute_count)
#define SUNLIT__MIN_SIZE_sunlit_mesh_attribute sizeof(sunlit_mesh_attribute)
#define SUNLIT__MIN_SIZE_sunlit_texture_params sizeof(sunlit_texture_params)
#define SUNLIT__MIN_SIZE_sunlit_texture_info sizeof(sunlit_texture_info)
#define SUNLIT__MIN_SIZE_sunlit_shader_op sizeof(sunlit_shader_op)
#define SUNLIT__MIN_SIZE_sunlit_shader_program \
    SUNLIT__SIZE_BEFORE(sunlit_shader_program, bump_filter_width)
#define SUNLIT__MIN_SIZE_sunlit_shading_point sizeof(sunlit_shading_point)
#define SUNLIT__MIN_SIZE_sunlit_lamp_params sizeof(sunlit_lamp_params)
#define SUNLIT__MIN_SIZE_sunlit_scene_info sizeof(sunlit_scene_info)
#define SUNLIT__MIN_SIZE_sunlit_camera_params sizeof(sunlit_camera_params)
#define SUNLIT__MIN_SIZE_sunlit_render_params \
    SUNLIT__SIZE_BEFORE(sunlit_render_params, film_transparent)
#define SUNLIT__MIN_SIZE_sunlit_render_progress sizeof(sunlit_render_progress)
#define SUNLIT__MIN_SIZE_sunlit_render_stats sizeof(sunlit_render_stats)

#endif
