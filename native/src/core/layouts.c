/*
 * layouts.c — the layout of every public struct as this library was
 * compiled (sizeof, minimum size, and each field's offsetof, sizeof and type
 * kind) and the values of every public enum, for bindings to check their
 * mirrors against (sunlit_struct_layout, sunlit_struct_field_type,
 * sunlit_enum_constant; addon/sunlit/native.py refuses to load on any
 * difference).
 *
 * The tables list fields and constants in declaration order.
 * tests/py/header_structs.py prints them from the headers, and
 * tests/py/test_struct_layouts.py fails when a header holds a struct, a
 * field, an enum or a constant these tables lack, or a field these tables
 * mark as another kind. What the tables say of a field's type is the
 * compiler's: its kind comes from _Generic on the field itself (C11
 * 6.5.1.1), and an enum field's name is checked against its type.
 */
#include "core.h"

#include <stddef.h>
#include <stdint.h>
#include <string.h>

typedef struct sunlit__field_layout {
    const char *name;
    size_t offset;
    size_t size;
    sunlit_field_kind kind;
    size_t element_size;
    size_t element_count;
    const char *enum_name; /* SUNLIT_FIELD_ENUM only */
} sunlit__field_layout;

typedef struct sunlit__struct_layout {
    const char *name;
    size_t size;
    size_t min_size;
    const sunlit__field_layout *fields;
    int field_count;
} sunlit__struct_layout;

typedef struct sunlit__enum_constant {
    const char *name;
    int64_t value;
} sunlit__enum_constant;

typedef struct sunlit__enum_layout {
    const char *name;
    size_t size;
    const sunlit__enum_constant *constants;
    int constant_count;
} sunlit__enum_layout;

/* The kind of an expression's type. The controlling expression of _Generic
 * undergoes lvalue conversion (C11 6.5.1.1p2, DR 481): qualifiers go and
 * an array becomes a pointer, so an array field is classified by its
 * element (FIELD_ARRAY) and a pointer field of any type lands in default.
 * An enum type is compatible with an integer type of the compiler's choice
 * (C11 6.7.2.2p4), so enum fields are marked by FIELD_ENUM, not here. */
#define KIND_OF(x)                                                                            \
    _Generic((x),                                                                             \
        signed char: SUNLIT_FIELD_SIGNED, short: SUNLIT_FIELD_SIGNED,                         \
        int: SUNLIT_FIELD_SIGNED, long: SUNLIT_FIELD_SIGNED, long long: SUNLIT_FIELD_SIGNED,  \
        unsigned char: SUNLIT_FIELD_UNSIGNED, unsigned short: SUNLIT_FIELD_UNSIGNED,          \
        unsigned int: SUNLIT_FIELD_UNSIGNED, unsigned long: SUNLIT_FIELD_UNSIGNED,            \
        unsigned long long: SUNLIT_FIELD_UNSIGNED, char: SUNLIT_FIELD_CHAR,                   \
        float: SUNLIT_FIELD_FLOAT, double: SUNLIT_FIELD_FLOAT,                                \
        long double: SUNLIT_FIELD_FLOAT, default: SUNLIT_FIELD_POINTER)

#define MEMBER(type, field) (((type *)0)->field)

/* A scalar field (a number or a pointer). */
#define FIELD(type, field)                                                                    \
    {#field, offsetof(type, field), sizeof MEMBER(type, field), KIND_OF(MEMBER(type, field)), \
     sizeof MEMBER(type, field), 1, NULL}
/* An array field: kind and size of its element, and its length. */
#define FIELD_ARRAY(type, field)                                                              \
    {#field, offsetof(type, field), sizeof MEMBER(type, field),                               \
     KIND_OF(MEMBER(type, field)[0]), sizeof MEMBER(type, field)[0],                          \
     sizeof MEMBER(type, field) / sizeof MEMBER(type, field)[0], NULL}
/* A field of enum type `enum_type`. The array size below is negative, and
 * the table does not compile, when the field's type is not compatible with
 * `enum_type`: a field of another enum, a double, a pointer, or a signed
 * int where the enum's compatible type is unsigned. */
#define FIELD_ENUM(type, field, enum_type)                                                    \
    {#field, offsetof(type, field),                                                           \
     sizeof MEMBER(type, field) +                                                             \
         0 * sizeof(char[_Generic(MEMBER(type, field), enum_type: 1, default: -1)]),          \
     SUNLIT_FIELD_ENUM, sizeof MEMBER(type, field), 1, #enum_type}
#define STRUCT(type, fields) \
    {#type, sizeof(type), SUNLIT__MIN_SIZE(type), fields, (int)(sizeof fields / sizeof fields[0])}

#define CONSTANT(constant) {#constant, (int64_t)(constant)}
#define ENUM(type, constants) \
    {#type, sizeof(type), constants, (int)(sizeof constants / sizeof constants[0])}

static const sunlit__field_layout device_params_fields[] = {
    FIELD(sunlit_device_params, size),
    FIELD(sunlit_device_params, thread_count),
};
static const sunlit__field_layout image_file_info_fields[] = {
    FIELD(sunlit_image_file_info, size),
    FIELD(sunlit_image_file_info, display_x),
    FIELD(sunlit_image_file_info, display_y),
    FIELD(sunlit_image_file_info, display_width),
    FIELD(sunlit_image_file_info, display_height),
    FIELD(sunlit_image_file_info, data_x),
    FIELD(sunlit_image_file_info, data_y),
    FIELD(sunlit_image_file_info, data_width),
    FIELD(sunlit_image_file_info, data_height),
    FIELD(sunlit_image_file_info, partial_data_window),
    FIELD(sunlit_image_file_info, uncovered_pixels),
    FIELD(sunlit_image_file_info, dropped_pixels),
    FIELD(sunlit_image_file_info, low_dynamic_range),
    FIELD(sunlit_image_file_info, decoded_to_linear),
    FIELD(sunlit_image_file_info, bits_per_channel),
};
static const sunlit__field_layout detect_params_fields[] = {
    FIELD(sunlit_detect_params, size),
    FIELD(sunlit_detect_params, t1_factor),
    FIELD(sunlit_detect_params, t3_factor),
    FIELD(sunlit_detect_params, radius_deg),
    FIELD(sunlit_detect_params, hemisphere_factor),
    FIELD(sunlit_detect_params, min_seed_luminance),
    FIELD(sunlit_detect_params, max_sources),
    FIELD_ENUM(sunlit_detect_params, fill, sunlit_fill_mode),
    FIELD(sunlit_detect_params, clip_tolerance),
};
static const sunlit__field_layout source_fields[] = {
    FIELD(sunlit_source, size),
    FIELD_ARRAY(sunlit_source, direction),
    FIELD(sunlit_source, elevation_deg),
    FIELD(sunlit_source, azimuth_deg),
    FIELD(sunlit_source, angular_radius_deg),
    FIELD(sunlit_source, solid_angle_sr),
    FIELD(sunlit_source, pixels),
    FIELD_ARRAY(sunlit_source, irradiance_rgb),
    FIELD(sunlit_source, illuminance_normal_lx),
    FIELD(sunlit_source, illuminance_h_lx),
    FIELD(sunlit_source, peak_luminance),
    FIELD(sunlit_source, clipped),
    FIELD(sunlit_source, disc_radius_deg),
    FIELD(sunlit_source, region_radius_deg),
    FIELD(sunlit_source, is_sun),
    FIELD(sunlit_source, colour_plausible),
    FIELD_ARRAY(sunlit_source, daylight_rgb),
    FIELD(sunlit_source, colour_duv),
};
static const sunlit__field_layout analysis_fields[] = {
    FIELD(sunlit_analysis, size),
    FIELD(sunlit_analysis, width),
    FIELD(sunlit_analysis, height),
    FIELD(sunlit_analysis, nits_per_unit),
    FIELD_ENUM(sunlit_analysis, nits_source, sunlit_nits_source),
    FIELD(sunlit_analysis, max_luminance),
    FIELD(sunlit_analysis, min_positive_luminance),
    FIELD(sunlit_analysis, dynamic_range),
    FIELD(sunlit_analysis, dynamic_range_floored),
    FIELD(sunlit_analysis, sources_illuminance_h),
    FIELD(sunlit_analysis, sky_illuminance_h),
    FIELD(sunlit_analysis, sun_sky_ratio),
    FIELD(sunlit_analysis, source_count),
    FIELD(sunlit_analysis, negative_pixels),
    FIELD(sunlit_analysis, nan_pixels),
    FIELD(sunlit_analysis, inf_pixels),
    FIELD_ENUM(sunlit_analysis, verdict, sunlit_verdict),
    FIELD(sunlit_analysis, warnings),
    FIELD(sunlit_analysis, clamped_pixels),
    FIELD(sunlit_analysis, implied_nits_per_unit),
};
static const sunlit__field_layout daylight_fields[] = {
    FIELD(sunlit_daylight, size),
    FIELD(sunlit_daylight, sun_elevation_deg),
    FIELD(sunlit_daylight, day_of_year),
    FIELD_ENUM(sunlit_daylight, condition, sunlit_sky_condition),
    FIELD(sunlit_daylight, eccentricity_factor),
    FIELD(sunlit_daylight, e_extraterrestrial_lx),
    FIELD(sunlit_daylight, air_mass),
    FIELD(sunlit_daylight, e_direct_normal_lx),
    FIELD(sunlit_daylight, e_direct_horizontal_lx),
    FIELD(sunlit_daylight, e_sky_horizontal_lx),
    FIELD(sunlit_daylight, e_global_horizontal_lx),
    FIELD(sunlit_daylight, ratio),
};
static const sunlit__field_layout sky_render_params_fields[] = {
    FIELD(sunlit_sky_render_params, size),
    FIELD(sunlit_sky_render_params, width),
    FIELD(sunlit_sky_render_params, cie_type),
    FIELD(sunlit_sky_render_params, sun_elevation_deg),
    FIELD(sunlit_sky_render_params, sun_azimuth_deg),
    FIELD(sunlit_sky_render_params, day_of_year),
    FIELD_ENUM(sunlit_sky_render_params, condition, sunlit_sky_condition),
    FIELD(sunlit_sky_render_params, include_sun),
    FIELD(sunlit_sky_render_params, sun_angular_radius_deg),
    FIELD(sunlit_sky_render_params, hdri_rotation_deg),
    FIELD(sunlit_sky_render_params, ground_albedo),
    FIELD(sunlit_sky_render_params, supersampling),
    FIELD(sunlit_sky_render_params, threads),
};
static const sunlit__field_layout sky_render_info_fields[] = {
    FIELD(sunlit_sky_render_info, size),
    FIELD(sunlit_sky_render_info, zenith_luminance_nits),
    FIELD(sunlit_sky_render_info, ground_luminance_nits),
    FIELD(sunlit_sky_render_info, sun_luminance_nits),
    FIELD(sunlit_sky_render_info, sun_solid_angle_sr),
    FIELD(sunlit_sky_render_info, sun_drawn_solid_angle_sr),
    FIELD_ARRAY(sunlit_sky_render_info, sun_direction_image),
    FIELD(sunlit_sky_render_info, sun_pixels),
    FIELD(sunlit_sky_render_info, map_sun_irradiance_lx),
};
static const sunlit__field_layout brdf_model_params_fields[] = {
    FIELD(sunlit_brdf_model_params, size),
    FIELD_ENUM(sunlit_brdf_model_params, model, sunlit_brdf_model),
    FIELD_ARRAY(sunlit_brdf_model_params, albedo_rgb),
    FIELD(sunlit_brdf_model_params, roughness),
    FIELD_ARRAY(sunlit_brdf_model_params, ior_n),
    FIELD_ARRAY(sunlit_brdf_model_params, ior_k),
    FIELD(sunlit_brdf_model_params, ior),
    FIELD(sunlit_brdf_model_params, coat_ior),
    FIELD(sunlit_brdf_model_params, coat_roughness),
    FIELD_ARRAY(sunlit_brdf_model_params, flake_rgb),
    FIELD_ARRAY(sunlit_brdf_model_params, flake_rgb_far),
    FIELD(sunlit_brdf_model_params, flake_roughness),
    FIELD(sunlit_brdf_model_params, flake_weight),
    FIELD(sunlit_brdf_model_params, pearlescent),
};
static const sunlit__field_layout datetime_fields[] = {
    FIELD(sunlit_datetime, size),
    FIELD(sunlit_datetime, year),
    FIELD(sunlit_datetime, month),
    FIELD(sunlit_datetime, day),
    FIELD(sunlit_datetime, hour),
    FIELD(sunlit_datetime, minute),
    FIELD(sunlit_datetime, second),
    FIELD(sunlit_datetime, utc_offset_hours),
};
static const sunlit__field_layout solar_params_fields[] = {
    FIELD(sunlit_solar_params, size),
    FIELD(sunlit_solar_params, latitude_deg),
    FIELD(sunlit_solar_params, longitude_deg),
    FIELD(sunlit_solar_params, elevation_m),
    FIELD(sunlit_solar_params, pressure_mbar),
    FIELD(sunlit_solar_params, temperature_c),
    FIELD(sunlit_solar_params, delta_t_s),
    FIELD(sunlit_solar_params, delta_ut1_s),
    FIELD(sunlit_solar_params, atmos_refraction_deg),
};
static const sunlit__field_layout sun_position_fields[] = {
    FIELD(sunlit_sun_position, size),
    FIELD(sunlit_sun_position, zenith_deg),
    FIELD(sunlit_sun_position, azimuth_deg),
    FIELD(sunlit_sun_position, elevation_deg),
    FIELD(sunlit_sun_position, elevation_unrefracted_deg),
    FIELD(sunlit_sun_position, refraction_deg),
    FIELD(sunlit_sun_position, right_ascension_deg),
    FIELD(sunlit_sun_position, declination_deg),
    FIELD(sunlit_sun_position, hour_angle_deg),
    FIELD(sunlit_sun_position, geocentric_right_ascension_deg),
    FIELD(sunlit_sun_position, geocentric_declination_deg),
    FIELD(sunlit_sun_position, equation_of_time_min),
    FIELD(sunlit_sun_position, earth_sun_distance_au),
    FIELD(sunlit_sun_position, julian_day),
};
static const sunlit__field_layout sun_day_fields[] = {
    FIELD(sunlit_sun_day, size),
    FIELD_ENUM(sunlit_sun_day, kind, sunlit_sun_day_kind),
    FIELD(sunlit_sun_day, sunrise_hours),
    FIELD(sunlit_sun_day, transit_hours),
    FIELD(sunlit_sun_day, sunset_hours),
    FIELD(sunlit_sun_day, transit_elevation_deg),
    FIELD(sunlit_sun_day, equation_of_time_min),
};
static const sunlit__field_layout location_fields[] = {
    FIELD(sunlit_location, size),
    FIELD(sunlit_location, name),
    FIELD(sunlit_location, country),
    FIELD(sunlit_location, latitude_deg),
    FIELD(sunlit_location, longitude_deg),
    FIELD(sunlit_location, elevation_m),
    FIELD(sunlit_location, utc_offset_hours),
    FIELD(sunlit_location, time_zone),
};
static const sunlit__field_layout time_zone_offset_fields[] = {
    FIELD(sunlit_time_zone_offset, size),
    FIELD(sunlit_time_zone_offset, utc_offset_hours),
    FIELD(sunlit_time_zone_offset, is_dst),
    FIELD_ARRAY(sunlit_time_zone_offset, abbreviation),
    FIELD_ENUM(sunlit_time_zone_offset, kind, sunlit_local_time_kind),
};
static const sunlit__field_layout scene_class_fields[] = {
    FIELD(sunlit_scene_class, size),
    FIELD_ENUM(sunlit_scene_class, kind, sunlit_scene_kind),
    FIELD(sunlit_scene_class, confidence),
    FIELD(sunlit_scene_class, evidence),
    FIELD(sunlit_scene_class, sun_index),
    FIELD(sunlit_scene_class, sun_elevation_deg),
    FIELD(sunlit_scene_class, sun_core_radius_deg),
    FIELD(sunlit_scene_class, sun_contrast),
    FIELD(sunlit_scene_class, sun_clipped),
    FIELD(sunlit_scene_class, sun_cct_k),
    FIELD(sunlit_scene_class, sun_duv),
    FIELD(sunlit_scene_class, sun_expected_cct_k),
    FIELD(sunlit_scene_class, second_source_share),
    FIELD(sunlit_scene_class, sources_near_horizon),
    FIELD(sunlit_scene_class, open_sky_fraction),
    FIELD(sunlit_scene_class, sky_cie_type),
    FIELD(sunlit_scene_class, sky_cie_rms_log_error),
    FIELD(sunlit_scene_class, sky_cct_k),
    FIELD(sunlit_scene_class, sky_daylight_distance),
    FIELD(sunlit_scene_class, upper_lower_ratio),
    FIELD(sunlit_scene_class, sky_luminance_nits),
    FIELD(sunlit_scene_class, calibrated),
    FIELD(sunlit_scene_class, sources_share),
    FIELD(sunlit_scene_class, light_concentration),
    FIELD(sunlit_scene_class, median_over_mean),
};
static const sunlit__field_layout compensation_params_fields[] = {
    FIELD(sunlit_compensation_params, size),
    FIELD_ENUM(sunlit_compensation_params, ratio_mode, sunlit_ratio_mode),
    FIELD(sunlit_compensation_params, fixed_ratio),
    FIELD(sunlit_compensation_params, sun_index),
    FIELD(sunlit_compensation_params, day_of_year),
    FIELD_ENUM(sunlit_compensation_params, condition, sunlit_sky_condition),
    FIELD(sunlit_compensation_params, force),
};
static const sunlit__field_layout compensation_fields[] = {
    FIELD(sunlit_compensation, size),
    FIELD(sunlit_compensation, sun_elevation_deg),
    FIELD(sunlit_compensation, fixed_ratio),
    FIELD(sunlit_compensation, ies_ratio),
    FIELD(sunlit_compensation, target_ratio),
    FIELD(sunlit_compensation, sky_illuminance_h_lx),
    FIELD(sunlit_compensation, sources_illuminance_h_lx),
    FIELD(sunlit_compensation, ratio_before),
    FIELD(sunlit_compensation, scale),
    FIELD(sunlit_compensation, already_met),
    FIELD(sunlit_compensation, sun_flux_measured_lx),
    FIELD(sunlit_compensation, sun_flux_corrected_lx),
    FIELD(sunlit_compensation, sun_illuminance_h_measured_lx),
    FIELD(sunlit_compensation, sun_illuminance_h_corrected_lx),
    FIELD(sunlit_compensation, sources_illuminance_h_corrected_lx),
    FIELD(sunlit_compensation, warnings),
    FIELD(sunlit_compensation, open_sky_fraction),
    FIELD(sunlit_compensation, extraterrestrial_lx),
    FIELD(sunlit_compensation, sun_clipped),
    FIELD(sunlit_compensation, sun_index),
    FIELD_ENUM(sunlit_compensation, scene_kind, sunlit_scene_kind),
    FIELD(sunlit_compensation, scene_confidence),
    FIELD(sunlit_compensation, sky_cie_type),
    FIELD(sunlit_compensation, sky_ratio),
    FIELD(sunlit_compensation, scale_asked),
};
static const sunlit__field_layout sun_fit_params_fields[] = {
    FIELD(sunlit_sun_fit_params, size),
    FIELD(sunlit_sun_fit_params, hdri_azimuth_deg),
    FIELD(sunlit_sun_fit_params, fit_time),
    FIELD(sunlit_sun_fit_params, fit_azimuth),
    FIELD(sunlit_sun_fit_params, window_hours),
    FIELD(sunlit_sun_fit_params, elevation_tolerance_deg),
};
static const sunlit__field_layout sun_fit_fields[] = {
    FIELD(sunlit_sun_fit, size),
    FIELD(sunlit_sun_fit, julian_day),
    FIELD(sunlit_sun_fit, time_shift_minutes),
    FIELD(sunlit_sun_fit, day_shift),
    FIELD(sunlit_sun_fit, hdri_azimuth_deg),
    FIELD(sunlit_sun_fit, model_elevation_deg),
    FIELD(sunlit_sun_fit, model_azimuth_deg),
    FIELD(sunlit_sun_fit, detected_elevation_deg),
    FIELD(sunlit_sun_fit, detected_azimuth_image_deg),
    FIELD(sunlit_sun_fit, detected_azimuth_world_deg),
    FIELD(sunlit_sun_fit, residual_deg),
    FIELD(sunlit_sun_fit, residual_before_deg),
    FIELD(sunlit_sun_fit, azimuth_defined),
    FIELD(sunlit_sun_fit, solutions),
    FIELD(sunlit_sun_fit, window_max_elevation_deg),
    FIELD(sunlit_sun_fit, window_min_elevation_deg),
};
static const sunlit__field_layout sky_type_fit_fields[] = {
    FIELD(sunlit_sky_type_fit, size),
    FIELD(sunlit_sky_type_fit, best_type),
    FIELD_ARRAY(sunlit_sky_type_fit, rms_log_error),
    FIELD_ARRAY(sunlit_sky_type_fit, zenith_map_value),
    FIELD(sunlit_sky_type_fit, pixels_used),
};
static const sunlit__field_layout sky_pixel_fields[] = {
    FIELD(sunlit_sky_pixel, size),
    FIELD(sunlit_sky_pixel, u),
    FIELD(sunlit_sky_pixel, v),
    FIELD(sunlit_sky_pixel, elevation_deg),
    FIELD(sunlit_sky_pixel, azimuth_deg),
    FIELD(sunlit_sky_pixel, sun_distance_deg),
    FIELD(sunlit_sky_pixel, score),
};
static const sunlit__field_layout reconstruction_params_fields[] = {
    FIELD(sunlit_reconstruction_params, size),
    FIELD(sunlit_reconstruction_params, sky_u),
    FIELD(sunlit_reconstruction_params, sky_v),
    FIELD(sunlit_reconstruction_params, sky_radius_deg),
    FIELD(sunlit_reconstruction_params, cie_type),
    FIELD_ENUM(sunlit_reconstruction_params, condition, sunlit_sky_condition),
    FIELD(sunlit_reconstruction_params, sun_index),
    FIELD(sunlit_reconstruction_params, min_sun_distance_deg),
    FIELD(sunlit_reconstruction_params, min_sky_elevation_deg),
    FIELD(sunlit_reconstruction_params, force),
};
static const sunlit__field_layout reconstruction_fields[] = {
    FIELD(sunlit_reconstruction, size),
    FIELD(sunlit_reconstruction, cie_type),
    FIELD(sunlit_reconstruction, cie_rms_log_error),
    FIELD(sunlit_reconstruction, day_of_year),
    FIELD(sunlit_reconstruction, zenith_luminance_nits),
    FIELD(sunlit_reconstruction, sky_u),
    FIELD(sunlit_reconstruction, sky_v),
    FIELD(sunlit_reconstruction, sky_elevation_deg),
    FIELD(sunlit_reconstruction, sky_sun_distance_deg),
    FIELD(sunlit_reconstruction, sky_relative_luminance),
    FIELD(sunlit_reconstruction, sky_model_nits),
    FIELD(sunlit_reconstruction, sky_map_value),
    FIELD(sunlit_reconstruction, nits_per_unit_before),
    FIELD(sunlit_reconstruction, nits_per_unit),
    FIELD(sunlit_reconstruction, sun_flux_measured_lx),
    FIELD(sunlit_reconstruction, sun_flux_corrected_lx),
    FIELD(sunlit_reconstruction, sun_illuminance_h_measured_lx),
    FIELD(sunlit_reconstruction, sun_illuminance_h_corrected_lx),
    FIELD(sunlit_reconstruction, sky_illuminance_h_measured_lx),
    FIELD(sunlit_reconstruction, sky_illuminance_h_model_lx),
    FIELD(sunlit_reconstruction, scale),
    FIELD(sunlit_reconstruction, warnings),
    FIELD(sunlit_reconstruction, open_sky_fraction),
    FIELD(sunlit_reconstruction, sky_pixel_log_error),
    FIELD(sunlit_reconstruction, sky_pixel_texture),
    FIELD(sunlit_reconstruction, sun_clipped),
    FIELD(sunlit_reconstruction, scale_model),
    FIELD(sunlit_reconstruction, sun_index),
    FIELD_ENUM(sunlit_reconstruction, scene_kind, sunlit_scene_kind),
    FIELD(sunlit_reconstruction, scene_confidence),
    FIELD(sunlit_reconstruction, sun_position_mismatch_deg),
};
static const sunlit__field_layout material_params_fields[] = {
    FIELD(sunlit_material_params, size),
    FIELD_ENUM(sunlit_material_params, type, sunlit_material_type),
    FIELD_ARRAY(sunlit_material_params, color_rgb),
    FIELD_ARRAY(sunlit_material_params, tint_rgb),
    FIELD(sunlit_material_params, roughness),
    FIELD(sunlit_material_params, ior),
    FIELD_ARRAY(sunlit_material_params, ior_n),
    FIELD_ARRAY(sunlit_material_params, ior_k),
    FIELD_ENUM(sunlit_material_params, fresnel_schlick, sunlit_fresnel_model),
    FIELD(sunlit_material_params, base),
    FIELD(sunlit_material_params, second),
    FIELD(sunlit_material_params, mix_weight),
    FIELD(sunlit_material_params, table),
    FIELD_ARRAY(sunlit_material_params, emission_rgb),
    FIELD(sunlit_material_params, color_input),
    FIELD(sunlit_material_params, tint_input),
    FIELD(sunlit_material_params, roughness_input),
    FIELD(sunlit_material_params, mix_weight_input),
    FIELD(sunlit_material_params, emission_input),
    FIELD(sunlit_material_params, shader),
    FIELD(sunlit_material_params, normal_input),
    FIELD(sunlit_material_params, alpha_input),
    FIELD(sunlit_material_params, multiscatter),
    FIELD(sunlit_material_params, coat_layering),
    FIELD_ARRAY(sunlit_material_params, reflection_tint_rgb),
    FIELD(sunlit_material_params, bump_shadowing),
    FIELD(sunlit_material_params, tangent_input),
    FIELD(sunlit_material_params, anisotropy_aspect),
    FIELD(sunlit_material_params, anisotropic_rotation),
    FIELD(sunlit_material_params, node_normal_input),
    FIELD(sunlit_material_params, emission_two_sided),
};
static const sunlit__field_layout material_sample_fields[] = {
    FIELD(sunlit_material_sample, size),
    FIELD_ARRAY(sunlit_material_sample, wi),
    FIELD_ARRAY(sunlit_material_sample, weight),
    FIELD(sunlit_material_sample, pdf_w),
    FIELD(sunlit_material_sample, flags),
};
static const sunlit__field_layout texture_params_fields[] = {
    FIELD(sunlit_texture_params, size),
    FIELD(sunlit_texture_params, path),
    FIELD(sunlit_texture_params, width),
    FIELD(sunlit_texture_params, height),
    FIELD(sunlit_texture_params, channels),
    FIELD(sunlit_texture_params, bits_per_channel),
    FIELD(sunlit_texture_params, pixels),
    FIELD_ENUM(sunlit_texture_params, colorspace, sunlit_texture_colorspace),
    FIELD_ENUM(sunlit_texture_params, alpha, sunlit_texture_alpha),
};
static const sunlit__field_layout texture_info_fields[] = {
    FIELD(sunlit_texture_info, size),
    FIELD(sunlit_texture_info, width),
    FIELD(sunlit_texture_info, height),
    FIELD(sunlit_texture_info, channels),
    FIELD(sunlit_texture_info, bits_per_channel),
    FIELD(sunlit_texture_info, image_bytes),
};
static const sunlit__field_layout shader_op_fields[] = {
    FIELD(sunlit_shader_op, size),
    FIELD(sunlit_shader_op, opcode),
    FIELD(sunlit_shader_op, mode),
    FIELD(sunlit_shader_op, out),
    FIELD_ARRAY(sunlit_shader_op, in),
    FIELD(sunlit_shader_op, resource),
    FIELD_ARRAY(sunlit_shader_op, constant),
};
static const sunlit__field_layout shader_program_fields[] = {
    FIELD(sunlit_shader_program, size),
    FIELD(sunlit_shader_program, ops),
    FIELD(sunlit_shader_program, op_count),
    FIELD(sunlit_shader_program, register_count),
    FIELD(sunlit_shader_program, textures),
    FIELD(sunlit_shader_program, texture_count),
    FIELD(sunlit_shader_program, attribute_names),
    FIELD(sunlit_shader_program, attribute_count),
    FIELD(sunlit_shader_program, data),
    FIELD(sunlit_shader_program, data_count),
    FIELD(sunlit_shader_program, bump_filter_width),
};
static const sunlit__field_layout shading_point_fields[] = {
    FIELD(sunlit_shading_point, size),
    FIELD_ARRAY(sunlit_shading_point, position),
    FIELD_ARRAY(sunlit_shading_point, normal),
    FIELD_ARRAY(sunlit_shading_point, geometric_normal),
    FIELD_ARRAY(sunlit_shading_point, incoming),
    FIELD_ARRAY(sunlit_shading_point, uv),
    FIELD_ARRAY(sunlit_shading_point, object_position),
    FIELD_ARRAY(sunlit_shading_point, generated),
    FIELD_ARRAY(sunlit_shading_point, object_normal),
    FIELD(sunlit_shading_point, backfacing),
    FIELD(sunlit_shading_point, attributes),
    FIELD(sunlit_shading_point, tangents),
};
static const sunlit__field_layout environment_params_fields[] = {
    FIELD(sunlit_environment_params, size),
    FIELD_ARRAY(sunlit_environment_params, rotation),
    FIELD(sunlit_environment_params, strength),
    FIELD(sunlit_environment_params, use_extraction),
    FIELD(sunlit_environment_params, source_scale),
    FIELD_ENUM(sunlit_environment_params, interpolation, sunlit_texture_interpolation),
};
static const sunlit__field_layout environment_info_fields[] = {
    FIELD(sunlit_environment_info, size),
    FIELD(sunlit_environment_info, width),
    FIELD(sunlit_environment_info, height),
    FIELD(sunlit_environment_info, light_count),
    FIELD(sunlit_environment_info, uses_extraction),
    FIELD(sunlit_environment_info, nits_per_unit),
    FIELD(sunlit_environment_info, map_power),
    FIELD(sunlit_environment_info, lights_power),
    FIELD(sunlit_environment_info, camera_map_power),
    FIELD(sunlit_environment_info, changed_pixels),
    FIELD(sunlit_environment_info, sampler_bytes),
    FIELD(sunlit_environment_info, total_bytes),
};
static const sunlit__field_layout environment_light_fields[] = {
    FIELD(sunlit_environment_light, size),
    FIELD_ARRAY(sunlit_environment_light, direction),
    FIELD_ARRAY(sunlit_environment_light, irradiance_rgb),
    FIELD(sunlit_environment_light, cone_half_angle_deg),
    FIELD(sunlit_environment_light, solid_angle_sr),
    FIELD_ARRAY(sunlit_environment_light, radiance_rgb),
    FIELD(sunlit_environment_light, power),
    FIELD(sunlit_environment_light, source_index),
    FIELD(sunlit_environment_light, is_sun),
};
static const sunlit__field_layout mesh_attribute_fields[] = {
    FIELD(sunlit_mesh_attribute, size),
    FIELD(sunlit_mesh_attribute, name),
    FIELD_ENUM(sunlit_mesh_attribute, kind, sunlit_mesh_attribute_kind),
    FIELD(sunlit_mesh_attribute, components),
    FIELD_ENUM(sunlit_mesh_attribute, mode, sunlit_attribute_mode),
    FIELD(sunlit_mesh_attribute, data),
};
static const sunlit__field_layout mesh_params_fields[] = {
    FIELD(sunlit_mesh_params, size),
    FIELD(sunlit_mesh_params, vertex_count),
    FIELD(sunlit_mesh_params, positions),
    FIELD(sunlit_mesh_params, triangle_count),
    FIELD(sunlit_mesh_params, indices),
    FIELD_ENUM(sunlit_mesh_params, normal_mode, sunlit_attribute_mode),
    FIELD(sunlit_mesh_params, normals),
    FIELD_ENUM(sunlit_mesh_params, uv_mode, sunlit_attribute_mode),
    FIELD(sunlit_mesh_params, uvs),
    FIELD(sunlit_mesh_params, material_indices),
    FIELD(sunlit_mesh_params, material),
    FIELD(sunlit_mesh_params, attribute_count),
    FIELD(sunlit_mesh_params, attributes),
    FIELD_ARRAY(sunlit_mesh_params, texspace_location),
    FIELD_ARRAY(sunlit_mesh_params, texspace_size),
};
static const sunlit__field_layout lamp_params_fields[] = {
    FIELD(sunlit_lamp_params, size),
    FIELD_ENUM(sunlit_lamp_params, type, sunlit_lamp_type),
    FIELD_ARRAY(sunlit_lamp_params, lamp_to_world),
    FIELD_ARRAY(sunlit_lamp_params, color_rgb),
    FIELD(sunlit_lamp_params, power),
    FIELD(sunlit_lamp_params, radius),
    FIELD(sunlit_lamp_params, spot_size_deg),
    FIELD(sunlit_lamp_params, spot_blend),
    FIELD(sunlit_lamp_params, size_x),
    FIELD(sunlit_lamp_params, size_y),
    FIELD(sunlit_lamp_params, angle_deg),
    FIELD(sunlit_lamp_params, visible_to_camera),
};
static const sunlit__field_layout scene_info_fields[] = {
    FIELD(sunlit_scene_info, size),
    FIELD(sunlit_scene_info, mesh_count),
    FIELD(sunlit_scene_info, instance_count),
    FIELD(sunlit_scene_info, material_count),
    FIELD(sunlit_scene_info, lamp_count),
    FIELD(sunlit_scene_info, triangle_count),
    FIELD(sunlit_scene_info, instanced_triangle_count),
    FIELD(sunlit_scene_info, emissive_triangle_count),
    FIELD(sunlit_scene_info, mesh_bytes),
    FIELD(sunlit_scene_info, corner_attribute_bytes),
    FIELD(sunlit_scene_info, instance_bytes),
    FIELD(sunlit_scene_info, light_bytes),
    FIELD(sunlit_scene_info, embree_bytes),
    FIELD_ARRAY(sunlit_scene_info, bounds_min),
    FIELD_ARRAY(sunlit_scene_info, bounds_max),
    FIELD(sunlit_scene_info, committed),
};
static const sunlit__field_layout camera_params_fields[] = {
    FIELD(sunlit_camera_params, size),
    FIELD_ENUM(sunlit_camera_params, type, sunlit_camera_type),
    FIELD_ARRAY(sunlit_camera_params, camera_to_world),
    FIELD(sunlit_camera_params, focal_length_mm),
    FIELD(sunlit_camera_params, sensor_width_mm),
    FIELD(sunlit_camera_params, sensor_height_mm),
    FIELD_ENUM(sunlit_camera_params, sensor_fit, sunlit_sensor_fit),
    FIELD(sunlit_camera_params, shift_x),
    FIELD(sunlit_camera_params, shift_y),
    FIELD(sunlit_camera_params, ortho_scale),
    FIELD(sunlit_camera_params, clip_start),
    FIELD(sunlit_camera_params, clip_end),
    FIELD(sunlit_camera_params, aperture_fstop),
    FIELD(sunlit_camera_params, focus_distance),
};
static const sunlit__field_layout render_params_fields[] = {
    FIELD(sunlit_render_params, size),
    FIELD(sunlit_render_params, width),
    FIELD(sunlit_render_params, height),
    FIELD(sunlit_render_params, border_x),
    FIELD(sunlit_render_params, border_y),
    FIELD(sunlit_render_params, border_width),
    FIELD(sunlit_render_params, border_height),
    FIELD(sunlit_render_params, samples),
    FIELD(sunlit_render_params, noise_threshold),
    FIELD(sunlit_render_params, noise_reference),
    FIELD(sunlit_render_params, min_samples),
    FIELD(sunlit_render_params, time_limit_s),
    FIELD(sunlit_render_params, max_bounces),
    FIELD(sunlit_render_params, rr_start_bounce),
    FIELD(sunlit_render_params, tile_size),
    FIELD(sunlit_render_params, seed),
    FIELD(sunlit_render_params, filter_width_px),
    FIELD(sunlit_render_params, samples_per_pass),
    FIELD_ENUM(sunlit_render_params, sampler, sunlit_sampler),
    FIELD(sunlit_render_params, film_transparent),
    FIELD(sunlit_render_params, shadow_catcher_pass),
    FIELD(sunlit_render_params, data_passes),
    FIELD(sunlit_render_params, light_groups),
    FIELD(sunlit_render_params, light_passes),
    FIELD(sunlit_render_params, cryptomatte_ranks),
    FIELD(sunlit_render_params, transparent_glass),
    FIELD(sunlit_render_params, transparent_glass_roughness),
    FIELD(sunlit_render_params, mist),
    FIELD(sunlit_render_params, mist_start),
    FIELD(sunlit_render_params, mist_depth),
    FIELD(sunlit_render_params, mist_exponent),
    FIELD(sunlit_render_params, uv_pass),
    FIELD(sunlit_render_params, ao_pass),
    FIELD(sunlit_render_params, ao_distance),
    FIELD(sunlit_render_params, normal_pass),
    FIELD(sunlit_render_params, clamp_direct),
    FIELD(sunlit_render_params, clamp_indirect),
    FIELD(sunlit_render_params, filter_glossy),
    FIELD(sunlit_render_params, caustics_reflective),
    FIELD(sunlit_render_params, caustics_refractive),
    FIELD(sunlit_render_params, light_tree),
};
static const sunlit__field_layout render_progress_fields[] = {
    FIELD(sunlit_render_progress, size),
    FIELD_ENUM(sunlit_render_progress, state, sunlit_render_state),
    FIELD(sunlit_render_progress, passes_done),
    FIELD(sunlit_render_progress, samples_done),
    FIELD(sunlit_render_progress, fraction_done),
    FIELD(sunlit_render_progress, elapsed_s),
    FIELD(sunlit_render_progress, relative_error_mean),
    FIELD(sunlit_render_progress, relative_error_p95),
    FIELD(sunlit_render_progress, pixels_converged),
    FIELD(sunlit_render_progress, pixels),
};
static const sunlit__field_layout render_stats_fields[] = {
    FIELD(sunlit_render_stats, size),
    FIELD_ARRAY(sunlit_render_stats, energy_by_depth),
    FIELD(sunlit_render_stats, energy_background),
    FIELD(sunlit_render_stats, energy_environment),
    FIELD(sunlit_render_stats, energy_parallel),
    FIELD(sunlit_render_stats, energy_lamps),
    FIELD(sunlit_render_stats, energy_emission),
    FIELD(sunlit_render_stats, energy_total),
    FIELD(sunlit_render_stats, recommended_max_bounces),
    FIELD(sunlit_render_stats, camera_rays),
    FIELD(sunlit_render_stats, intersection_rays),
    FIELD(sunlit_render_stats, occlusion_rays),
    FIELD(sunlit_render_stats, elapsed_s),
    FIELD(sunlit_render_stats, rays_per_second),
    FIELD(sunlit_render_stats, film_bytes),
    FIELD(sunlit_render_stats, dropped_contributions),
};

static const sunlit__struct_layout layouts[] = {
    STRUCT(sunlit_device_params, device_params_fields),
    STRUCT(sunlit_image_file_info, image_file_info_fields),
    STRUCT(sunlit_detect_params, detect_params_fields),
    STRUCT(sunlit_source, source_fields),
    STRUCT(sunlit_analysis, analysis_fields),
    STRUCT(sunlit_daylight, daylight_fields),
    STRUCT(sunlit_sky_render_params, sky_render_params_fields),
    STRUCT(sunlit_sky_render_info, sky_render_info_fields),
    STRUCT(sunlit_brdf_model_params, brdf_model_params_fields),
    STRUCT(sunlit_datetime, datetime_fields),
    STRUCT(sunlit_solar_params, solar_params_fields),
    STRUCT(sunlit_sun_position, sun_position_fields),
    STRUCT(sunlit_sun_day, sun_day_fields),
    STRUCT(sunlit_location, location_fields),
    STRUCT(sunlit_time_zone_offset, time_zone_offset_fields),
    STRUCT(sunlit_scene_class, scene_class_fields),
    STRUCT(sunlit_compensation_params, compensation_params_fields),
    STRUCT(sunlit_compensation, compensation_fields),
    STRUCT(sunlit_sun_fit_params, sun_fit_params_fields),
    STRUCT(sunlit_sun_fit, sun_fit_fields),
    STRUCT(sunlit_sky_type_fit, sky_type_fit_fields),
    STRUCT(sunlit_sky_pixel, sky_pixel_fields),
    STRUCT(sunlit_reconstruction_params, reconstruction_params_fields),
    STRUCT(sunlit_reconstruction, reconstruction_fields),
    STRUCT(sunlit_material_params, material_params_fields),
    STRUCT(sunlit_material_sample, material_sample_fields),
    STRUCT(sunlit_texture_params, texture_params_fields),
    STRUCT(sunlit_texture_info, texture_info_fields),
    STRUCT(sunlit_shader_op, shader_op_fields),
    STRUCT(sunlit_shader_program, shader_program_fields),
    STRUCT(sunlit_shading_point, shading_point_fields),
    STRUCT(sunlit_environment_params, environment_params_fields),
    STRUCT(sunlit_environment_info, environment_info_fields),
    STRUCT(sunlit_environment_light, environment_light_fields),
    STRUCT(sunlit_mesh_attribute, mesh_attribute_fields),
    STRUCT(sunlit_mesh_params, mesh_params_fields),
    STRUCT(sunlit_lamp_params, lamp_params_fields),
    STRUCT(sunlit_scene_info, scene_info_fields),
    STRUCT(sunlit_camera_params, camera_params_fields),
    STRUCT(sunlit_render_params, render_params_fields),
    STRUCT(sunlit_render_progress, render_progress_fields),
    STRUCT(sunlit_render_stats, render_stats_fields),
};

static const sunlit__enum_constant status_constants[] = {
    CONSTANT(SUNLIT_OK),
    CONSTANT(SUNLIT_ERROR_INVALID_ARGUMENT),
    CONSTANT(SUNLIT_ERROR_OUT_OF_MEMORY),
    CONSTANT(SUNLIT_ERROR_IO),
    CONSTANT(SUNLIT_ERROR_FORMAT),
    CONSTANT(SUNLIT_ERROR_UNSUPPORTED),
    CONSTANT(SUNLIT_ERROR_NO_SOLUTION),
    CONSTANT(SUNLIT_ERROR_CANCELLED),
    CONSTANT(SUNLIT_ERROR_INTERNAL),
    CONSTANT(SUNLIT_ERROR_BUSY),
};
static const sunlit__enum_constant field_kind_constants[] = {
    CONSTANT(SUNLIT_FIELD_SIGNED),
    CONSTANT(SUNLIT_FIELD_UNSIGNED),
    CONSTANT(SUNLIT_FIELD_FLOAT),
    CONSTANT(SUNLIT_FIELD_CHAR),
    CONSTANT(SUNLIT_FIELD_POINTER),
    CONSTANT(SUNLIT_FIELD_ENUM),
};
static const sunlit__enum_constant nits_source_constants[] = {
    CONSTANT(SUNLIT_NITS_DEFAULT),
    CONSTANT(SUNLIT_NITS_FILE),
    CONSTANT(SUNLIT_NITS_CALLER),
};
static const sunlit__enum_constant fill_mode_constants[] = {
    CONSTANT(SUNLIT_FILL_ZERO),
    CONSTANT(SUNLIT_FILL_SURROUND),
};
static const sunlit__enum_constant warning_constants[] = {
    CONSTANT(SUNLIT_WARN_NOT_2_TO_1),
    CONSTANT(SUNLIT_WARN_NEGATIVE_PIXELS),
    CONSTANT(SUNLIT_WARN_NONFINITE_PIXELS),
    CONSTANT(SUNLIT_WARN_CLIPPED_SOURCE),
    CONSTANT(SUNLIT_WARN_NO_SOURCE),
    CONSTANT(SUNLIT_WARN_LOW_DYNAMIC_RANGE),
    CONSTANT(SUNLIT_WARN_NITS_ASSUMED),
    CONSTANT(SUNLIT_WARN_SUN_UNDERESTIMATED),
    CONSTANT(SUNLIT_WARN_IMPLAUSIBLE_COLOUR),
    CONSTANT(SUNLIT_WARN_CLAMPED_CHANNELS),
    CONSTANT(SUNLIT_WARN_LOW_DYNAMIC_RANGE_FILE),
    CONSTANT(SUNLIT_WARN_PARTIAL_DATA_WINDOW),
    CONSTANT(SUNLIT_WARN_SUN_ABOVE_EXTRATERRESTRIAL),
    CONSTANT(SUNLIT_WARN_SKY_ABOVE_EXTRATERRESTRIAL),
};
static const sunlit__enum_constant verdict_constants[] = {
    CONSTANT(SUNLIT_VERDICT_LOW_RANGE),
    CONSTANT(SUNLIT_VERDICT_PARTLY_CLOUDY),
    CONSTANT(SUNLIT_VERDICT_VISIBLE_SUN),
    CONSTANT(SUNLIT_VERDICT_NEEDS_CALIBRATION),
};
static const sunlit__enum_constant sky_condition_constants[] = {
    CONSTANT(SUNLIT_SKY_CLEAR),
    CONSTANT(SUNLIT_SKY_PARTLY_CLOUDY),
    CONSTANT(SUNLIT_SKY_OVERCAST),
};
static const sunlit__enum_constant brdf_axis_constants[] = {
    CONSTANT(SUNLIT_BRDF_AXIS_SIGMA),
    CONSTANT(SUNLIT_BRDF_AXIS_THETA),
    CONSTANT(SUNLIT_BRDF_AXIS_PHI),
};
static const sunlit__enum_constant brdf_model_constants[] = {
    CONSTANT(SUNLIT_BRDF_LAMBERT),
    CONSTANT(SUNLIT_BRDF_GGX_CONDUCTOR),
    CONSTANT(SUNLIT_BRDF_GGX_DIELECTRIC),
    CONSTANT(SUNLIT_BRDF_CAR_PAINT),
};
static const sunlit__enum_constant sun_day_kind_constants[] = {
    CONSTANT(SUNLIT_SUN_DAY_NORMAL),
    CONSTANT(SUNLIT_SUN_DAY_POLAR_DAY),
    CONSTANT(SUNLIT_SUN_DAY_POLAR_NIGHT),
};
static const sunlit__enum_constant local_time_kind_constants[] = {
    CONSTANT(SUNLIT_LOCAL_TIME_UNIQUE),
    CONSTANT(SUNLIT_LOCAL_TIME_REPEATED),
    CONSTANT(SUNLIT_LOCAL_TIME_SKIPPED),
};
static const sunlit__enum_constant scene_kind_constants[] = {
    CONSTANT(SUNLIT_SCENE_DAYLIGHT_SUN),
    CONSTANT(SUNLIT_SCENE_DAYLIGHT_NO_SUN),
    CONSTANT(SUNLIT_SCENE_TWILIGHT),
    CONSTANT(SUNLIT_SCENE_NIGHT),
    CONSTANT(SUNLIT_SCENE_INTERIOR),
    CONSTANT(SUNLIT_SCENE_STUDIO),
};
static const sunlit__enum_constant scene_evidence_constants[] = {
    CONSTANT(SUNLIT_EVIDENCE_SOLAR_DISC),
    CONSTANT(SUNLIT_EVIDENCE_NO_SOLAR_DISC),
    CONSTANT(SUNLIT_EVIDENCE_OPEN_SKY),
    CONSTANT(SUNLIT_EVIDENCE_LITTLE_OPEN_SKY),
    CONSTANT(SUNLIT_EVIDENCE_COMPARABLE_SOURCES),
    CONSTANT(SUNLIT_EVIDENCE_DARK_SURROUND),
    CONSTANT(SUNLIT_EVIDENCE_LOW_SUN),
    CONSTANT(SUNLIT_EVIDENCE_DARK_SKY),
    CONSTANT(SUNLIT_EVIDENCE_DAYLIGHT_LEVEL),
    CONSTANT(SUNLIT_EVIDENCE_LAMPS_AT_HORIZON),
    CONSTANT(SUNLIT_EVIDENCE_DAYLIGHT_SKY_COLOUR),
    CONSTANT(SUNLIT_EVIDENCE_SKY_COLOUR_NOT_DAYLIGHT),
    CONSTANT(SUNLIT_EVIDENCE_SUN_COLOUR_FITS_ELEVATION),
    CONSTANT(SUNLIT_EVIDENCE_LAMP_COLOUR),
    CONSTANT(SUNLIT_EVIDENCE_OVERCAST_SKY),
    CONSTANT(SUNLIT_EVIDENCE_SUNNY_SKY),
    CONSTANT(SUNLIT_EVIDENCE_SOURCES_OUTSHINE_SKY),
    CONSTANT(SUNLIT_EVIDENCE_CONCENTRATED_LIGHT),
};
static const sunlit__enum_constant correction_warning_constants[] = {
    CONSTANT(SUNLIT_CORRECT_WARN_SUN_ABOVE_EXTRATERRESTRIAL),
    CONSTANT(SUNLIT_CORRECT_WARN_CLIPPED_SUN),
    CONSTANT(SUNLIT_CORRECT_WARN_CLIPPED_NOT_SCALED_DOWN),
    CONSTANT(SUNLIT_CORRECT_WARN_POOR_SKY_FIT),
    CONSTANT(SUNLIT_CORRECT_WARN_SKY_PIXEL_NOT_OPEN),
    CONSTANT(SUNLIT_CORRECT_WARN_SKY_OBSTRUCTED),
    CONSTANT(SUNLIT_CORRECT_WARN_CORRECTED_ABOVE_EXTRATERRESTRIAL),
    CONSTANT(SUNLIT_CORRECT_WARN_UNCALIBRATED),
    CONSTANT(SUNLIT_CORRECT_WARN_NOT_DAYLIGHT),
    CONSTANT(SUNLIT_CORRECT_WARN_NO_SUN_TARGET),
    CONSTANT(SUNLIT_CORRECT_WARN_RATIO_FAR_FROM_SKY),
    CONSTANT(SUNLIT_CORRECT_WARN_SUN_POSITION_MISMATCH),
};
static const sunlit__enum_constant ratio_mode_constants[] = {
    CONSTANT(SUNLIT_RATIO_FIXED),
    CONSTANT(SUNLIT_RATIO_IES),
    CONSTANT(SUNLIT_RATIO_FITTED_SKY),
};
static const sunlit__enum_constant material_type_constants[] = {
    CONSTANT(SUNLIT_MATERIAL_LAMBERT),
    CONSTANT(SUNLIT_MATERIAL_CONDUCTOR),
    CONSTANT(SUNLIT_MATERIAL_DIELECTRIC),
    CONSTANT(SUNLIT_MATERIAL_THIN_GLASS),
    CONSTANT(SUNLIT_MATERIAL_COAT),
    CONSTANT(SUNLIT_MATERIAL_MIX),
    CONSTANT(SUNLIT_MATERIAL_EMISSION),
    CONSTANT(SUNLIT_MATERIAL_TABLE),
    CONSTANT(SUNLIT_MATERIAL_DISNEY_DIFFUSE),
    CONSTANT(SUNLIT_MATERIAL_ADD),
    CONSTANT(SUNLIT_MATERIAL_SHEEN_3X),
    CONSTANT(SUNLIT_MATERIAL_HOLDOUT),
};
static const sunlit__enum_constant fresnel_model_constants[] = {
    CONSTANT(SUNLIT_FRESNEL_COMPLEX),
    CONSTANT(SUNLIT_FRESNEL_SCHLICK),
    CONSTANT(SUNLIT_FRESNEL_PRINCIPLED_3X),
};
static const sunlit__enum_constant metal_constants[] = {
    CONSTANT(SUNLIT_METAL_ALUMINIUM),
    CONSTANT(SUNLIT_METAL_CHROMIUM),
    CONSTANT(SUNLIT_METAL_GOLD),
    CONSTANT(SUNLIT_METAL_SILVER),
    CONSTANT(SUNLIT_METAL_COPPER),
};
static const sunlit__enum_constant material_flags_constants[] = {
    CONSTANT(SUNLIT_MATERIAL_REFLECTION),
    CONSTANT(SUNLIT_MATERIAL_TRANSMISSION),
    CONSTANT(SUNLIT_MATERIAL_DELTA),
};
static const sunlit__enum_constant texture_colorspace_constants[] = {
    CONSTANT(SUNLIT_TEXTURE_SRGB),
    CONSTANT(SUNLIT_TEXTURE_LINEAR),
    CONSTANT(SUNLIT_TEXTURE_DATA),
};
static const sunlit__enum_constant texture_alpha_constants[] = {
    CONSTANT(SUNLIT_TEXTURE_ALPHA_STRAIGHT),
    CONSTANT(SUNLIT_TEXTURE_ALPHA_PREMULTIPLIED),
    CONSTANT(SUNLIT_TEXTURE_ALPHA_CHANNEL_PACKED),
    CONSTANT(SUNLIT_TEXTURE_ALPHA_IGNORE),
};
static const sunlit__enum_constant texture_interpolation_constants[] = {
    CONSTANT(SUNLIT_INTERPOLATION_LINEAR),
    CONSTANT(SUNLIT_INTERPOLATION_CLOSEST),
    CONSTANT(SUNLIT_INTERPOLATION_CUBIC),
    CONSTANT(SUNLIT_INTERPOLATION_SMART),
};
static const sunlit__enum_constant texture_extension_constants[] = {
    CONSTANT(SUNLIT_EXTENSION_REPEAT),
    CONSTANT(SUNLIT_EXTENSION_EXTEND),
    CONSTANT(SUNLIT_EXTENSION_CLIP),
    CONSTANT(SUNLIT_EXTENSION_MIRROR),
};
static const sunlit__enum_constant shader_input_constants[] = {
    CONSTANT(SUNLIT_INPUT_POSITION),
    CONSTANT(SUNLIT_INPUT_NORMAL),
    CONSTANT(SUNLIT_INPUT_GEOMETRIC_NORMAL),
    CONSTANT(SUNLIT_INPUT_INCOMING),
    CONSTANT(SUNLIT_INPUT_UV),
    CONSTANT(SUNLIT_INPUT_OBJECT),
    CONSTANT(SUNLIT_INPUT_GENERATED),
    CONSTANT(SUNLIT_INPUT_BACKFACING),
    CONSTANT(SUNLIT_INPUT_OBJECT_NORMAL),
    CONSTANT(SUNLIT_INPUT_COUNT),
};
static const sunlit__enum_constant shader_opcode_constants[] = {
    CONSTANT(SUNLIT_OP_CONSTANT),
    CONSTANT(SUNLIT_OP_INPUT),
    CONSTANT(SUNLIT_OP_ATTRIBUTE),
    CONSTANT(SUNLIT_OP_IMAGE),
    CONSTANT(SUNLIT_OP_MATH),
    CONSTANT(SUNLIT_OP_VECTOR_MATH),
    CONSTANT(SUNLIT_OP_MIX_COLOR),
    CONSTANT(SUNLIT_OP_MIX_LINEAR),
    CONSTANT(SUNLIT_OP_SWIZZLE),
    CONSTANT(SUNLIT_OP_COLOR_MODEL),
    CONSTANT(SUNLIT_OP_HUE_SATURATION),
    CONSTANT(SUNLIT_OP_BRIGHT_CONTRAST),
    CONSTANT(SUNLIT_OP_GAMMA),
    CONSTANT(SUNLIT_OP_INVERT),
    CONSTANT(SUNLIT_OP_MAP_RANGE),
    CONSTANT(SUNLIT_OP_CLAMP),
    CONSTANT(SUNLIT_OP_COLOR_RAMP),
    CONSTANT(SUNLIT_OP_CURVES),
    CONSTANT(SUNLIT_OP_NORMAL_MAP),
    CONSTANT(SUNLIT_OP_FRESNEL),
    CONSTANT(SUNLIT_OP_LAYER_WEIGHT),
    CONSTANT(SUNLIT_OP_MAPPING),
    CONSTANT(SUNLIT_OP_CHECKER),
    CONSTANT(SUNLIT_OP_GRADIENT),
    CONSTANT(SUNLIT_OP_NOISE),
    CONSTANT(SUNLIT_OP_VORONOI),
    CONSTANT(SUNLIT_OP_WAVE),
    CONSTANT(SUNLIT_OP_BRICK),
    CONSTANT(SUNLIT_OP_MUSGRAVE),
    CONSTANT(SUNLIT_OP_BUMP),
    CONSTANT(SUNLIT_OP_TANGENT),
    CONSTANT(SUNLIT_OP_COUNT),
};
static const sunlit__enum_constant math_operation_constants[] = {
    CONSTANT(SUNLIT_MATH_ADD),
    CONSTANT(SUNLIT_MATH_SUBTRACT),
    CONSTANT(SUNLIT_MATH_MULTIPLY),
    CONSTANT(SUNLIT_MATH_DIVIDE),
    CONSTANT(SUNLIT_MATH_MULTIPLY_ADD),
    CONSTANT(SUNLIT_MATH_POWER),
    CONSTANT(SUNLIT_MATH_LOGARITHM),
    CONSTANT(SUNLIT_MATH_SQRT),
    CONSTANT(SUNLIT_MATH_INVERSE_SQRT),
    CONSTANT(SUNLIT_MATH_ABSOLUTE),
    CONSTANT(SUNLIT_MATH_EXPONENT),
    CONSTANT(SUNLIT_MATH_MINIMUM),
    CONSTANT(SUNLIT_MATH_MAXIMUM),
    CONSTANT(SUNLIT_MATH_LESS_THAN),
    CONSTANT(SUNLIT_MATH_GREATER_THAN),
    CONSTANT(SUNLIT_MATH_SIGN),
    CONSTANT(SUNLIT_MATH_COMPARE),
    CONSTANT(SUNLIT_MATH_SMOOTH_MIN),
    CONSTANT(SUNLIT_MATH_SMOOTH_MAX),
    CONSTANT(SUNLIT_MATH_ROUND),
    CONSTANT(SUNLIT_MATH_FLOOR),
    CONSTANT(SUNLIT_MATH_CEIL),
    CONSTANT(SUNLIT_MATH_TRUNC),
    CONSTANT(SUNLIT_MATH_FRACT),
    CONSTANT(SUNLIT_MATH_MODULO),
    CONSTANT(SUNLIT_MATH_FLOORED_MODULO),
    CONSTANT(SUNLIT_MATH_WRAP),
    CONSTANT(SUNLIT_MATH_SNAP),
    CONSTANT(SUNLIT_MATH_PINGPONG),
    CONSTANT(SUNLIT_MATH_SINE),
    CONSTANT(SUNLIT_MATH_COSINE),
    CONSTANT(SUNLIT_MATH_TANGENT),
    CONSTANT(SUNLIT_MATH_ARCSINE),
    CONSTANT(SUNLIT_MATH_ARCCOSINE),
    CONSTANT(SUNLIT_MATH_ARCTANGENT),
    CONSTANT(SUNLIT_MATH_ARCTAN2),
    CONSTANT(SUNLIT_MATH_SINH),
    CONSTANT(SUNLIT_MATH_COSH),
    CONSTANT(SUNLIT_MATH_TANH),
    CONSTANT(SUNLIT_MATH_RADIANS),
    CONSTANT(SUNLIT_MATH_DEGREES),
    CONSTANT(SUNLIT_MATH_OPERATION_COUNT),
};
static const sunlit__enum_constant vector_math_operation_constants[] = {
    CONSTANT(SUNLIT_VMATH_ADD),
    CONSTANT(SUNLIT_VMATH_SUBTRACT),
    CONSTANT(SUNLIT_VMATH_MULTIPLY),
    CONSTANT(SUNLIT_VMATH_DIVIDE),
    CONSTANT(SUNLIT_VMATH_MULTIPLY_ADD),
    CONSTANT(SUNLIT_VMATH_CROSS_PRODUCT),
    CONSTANT(SUNLIT_VMATH_PROJECT),
    CONSTANT(SUNLIT_VMATH_REFLECT),
    CONSTANT(SUNLIT_VMATH_REFRACT),
    CONSTANT(SUNLIT_VMATH_FACEFORWARD),
    CONSTANT(SUNLIT_VMATH_DOT_PRODUCT),
    CONSTANT(SUNLIT_VMATH_DISTANCE),
    CONSTANT(SUNLIT_VMATH_LENGTH),
    CONSTANT(SUNLIT_VMATH_SCALE),
    CONSTANT(SUNLIT_VMATH_NORMALIZE),
    CONSTANT(SUNLIT_VMATH_ABSOLUTE),
    CONSTANT(SUNLIT_VMATH_POWER),
    CONSTANT(SUNLIT_VMATH_SIGN),
    CONSTANT(SUNLIT_VMATH_MINIMUM),
    CONSTANT(SUNLIT_VMATH_MAXIMUM),
    CONSTANT(SUNLIT_VMATH_FLOOR),
    CONSTANT(SUNLIT_VMATH_CEIL),
    CONSTANT(SUNLIT_VMATH_FRACTION),
    CONSTANT(SUNLIT_VMATH_MODULO),
    CONSTANT(SUNLIT_VMATH_WRAP),
    CONSTANT(SUNLIT_VMATH_SNAP),
    CONSTANT(SUNLIT_VMATH_SINE),
    CONSTANT(SUNLIT_VMATH_COSINE),
    CONSTANT(SUNLIT_VMATH_TANGENT),
    CONSTANT(SUNLIT_VMATH_OPERATION_COUNT),
};
static const sunlit__enum_constant blend_mode_constants[] = {
    CONSTANT(SUNLIT_BLEND_MIX),
    CONSTANT(SUNLIT_BLEND_DARKEN),
    CONSTANT(SUNLIT_BLEND_MULTIPLY),
    CONSTANT(SUNLIT_BLEND_BURN),
    CONSTANT(SUNLIT_BLEND_LIGHTEN),
    CONSTANT(SUNLIT_BLEND_SCREEN),
    CONSTANT(SUNLIT_BLEND_DODGE),
    CONSTANT(SUNLIT_BLEND_ADD),
    CONSTANT(SUNLIT_BLEND_OVERLAY),
    CONSTANT(SUNLIT_BLEND_SOFT_LIGHT),
    CONSTANT(SUNLIT_BLEND_LINEAR_LIGHT),
    CONSTANT(SUNLIT_BLEND_DIFFERENCE),
    CONSTANT(SUNLIT_BLEND_EXCLUSION),
    CONSTANT(SUNLIT_BLEND_SUBTRACT),
    CONSTANT(SUNLIT_BLEND_DIVIDE),
    CONSTANT(SUNLIT_BLEND_HUE),
    CONSTANT(SUNLIT_BLEND_SATURATION),
    CONSTANT(SUNLIT_BLEND_COLOR),
    CONSTANT(SUNLIT_BLEND_VALUE),
    CONSTANT(SUNLIT_BLEND_MODE_COUNT),
};
static const sunlit__enum_constant attribute_mode_constants[] = {
    CONSTANT(SUNLIT_ATTRIBUTE_NONE),
    CONSTANT(SUNLIT_ATTRIBUTE_PER_VERTEX),
    CONSTANT(SUNLIT_ATTRIBUTE_PER_CORNER),
};
static const sunlit__enum_constant mesh_attribute_kind_constants[] = {
    CONSTANT(SUNLIT_MESH_ATTRIBUTE_GENERIC),
    CONSTANT(SUNLIT_MESH_ATTRIBUTE_TANGENT),
};
static const sunlit__enum_constant lamp_type_constants[] = {
    CONSTANT(SUNLIT_LAMP_POINT),
    CONSTANT(SUNLIT_LAMP_SPOT),
    CONSTANT(SUNLIT_LAMP_AREA_RECTANGLE),
    CONSTANT(SUNLIT_LAMP_AREA_DISK),
    CONSTANT(SUNLIT_LAMP_SUN),
};
static const sunlit__enum_constant bounce_ray_constants[] = {
    CONSTANT(SUNLIT_BOUNCE_DIFFUSE),
    CONSTANT(SUNLIT_BOUNCE_GLOSSY),
    CONSTANT(SUNLIT_BOUNCE_TRANSMISSION),
};
static const sunlit__enum_constant camera_type_constants[] = {
    CONSTANT(SUNLIT_CAMERA_PERSPECTIVE),
    CONSTANT(SUNLIT_CAMERA_ORTHOGRAPHIC),
};
static const sunlit__enum_constant sensor_fit_constants[] = {
    CONSTANT(SUNLIT_SENSOR_FIT_AUTO),
    CONSTANT(SUNLIT_SENSOR_FIT_HORIZONTAL),
    CONSTANT(SUNLIT_SENSOR_FIT_VERTICAL),
};
static const sunlit__enum_constant sampler_constants[] = {
    CONSTANT(SUNLIT_SAMPLER_INDEPENDENT),
    CONSTANT(SUNLIT_SAMPLER_SOBOL),
};
static const sunlit__enum_constant render_state_constants[] = {
    CONSTANT(SUNLIT_RENDER_CREATED),
    CONSTANT(SUNLIT_RENDER_RUNNING),
    CONSTANT(SUNLIT_RENDER_FINISHED),
    CONSTANT(SUNLIT_RENDER_CANCELLED),
    CONSTANT(SUNLIT_RENDER_FAILED),
};
static const sunlit__enum_constant id_kind_constants[] = {
    CONSTANT(SUNLIT_ID_INSTANCE),
    CONSTANT(SUNLIT_ID_MATERIAL),
};
static const sunlit__enum_constant pass_constants[] = {
    CONSTANT(SUNLIT_PASS_COMBINED),
    CONSTANT(SUNLIT_PASS_ALBEDO),
    CONSTANT(SUNLIT_PASS_NORMAL),
    CONSTANT(SUNLIT_PASS_VARIANCE),
    CONSTANT(SUNLIT_PASS_SAMPLE_COUNT),
    CONSTANT(SUNLIT_PASS_SHADOW_CATCHER),
    CONSTANT(SUNLIT_PASS_SHADOW_CATCHER_MATTE),
    CONSTANT(SUNLIT_PASS_DEPTH),
    CONSTANT(SUNLIT_PASS_INSTANCE_ID),
    CONSTANT(SUNLIT_PASS_MATERIAL_INDEX),
    CONSTANT(SUNLIT_PASS_DIFFUSE_DIRECT),
    CONSTANT(SUNLIT_PASS_DIFFUSE_INDIRECT),
    CONSTANT(SUNLIT_PASS_DIFFUSE_COLOR),
    CONSTANT(SUNLIT_PASS_GLOSSY_DIRECT),
    CONSTANT(SUNLIT_PASS_GLOSSY_INDIRECT),
    CONSTANT(SUNLIT_PASS_GLOSSY_COLOR),
    CONSTANT(SUNLIT_PASS_TRANSMISSION_DIRECT),
    CONSTANT(SUNLIT_PASS_TRANSMISSION_INDIRECT),
    CONSTANT(SUNLIT_PASS_TRANSMISSION_COLOR),
    CONSTANT(SUNLIT_PASS_EMISSION),
    CONSTANT(SUNLIT_PASS_ENVIRONMENT),
    CONSTANT(SUNLIT_PASS_MIST),
    CONSTANT(SUNLIT_PASS_UV),
    CONSTANT(SUNLIT_PASS_AO),
    CONSTANT(SUNLIT_PASS_SURFACE_NORMAL),
};

static const sunlit__enum_layout enums[] = {
    ENUM(sunlit_status, status_constants),
    ENUM(sunlit_field_kind, field_kind_constants),
    ENUM(sunlit_nits_source, nits_source_constants),
    ENUM(sunlit_fill_mode, fill_mode_constants),
    ENUM(sunlit_warning, warning_constants),
    ENUM(sunlit_verdict, verdict_constants),
    ENUM(sunlit_sky_condition, sky_condition_constants),
    ENUM(sunlit_brdf_axis, brdf_axis_constants),
    ENUM(sunlit_brdf_model, brdf_model_constants),
    ENUM(sunlit_sun_day_kind, sun_day_kind_constants),
    ENUM(sunlit_local_time_kind, local_time_kind_constants),
    ENUM(sunlit_scene_kind, scene_kind_constants),
    ENUM(sunlit_scene_evidence, scene_evidence_constants),
    ENUM(sunlit_correction_warning, correction_warning_constants),
    ENUM(sunlit_ratio_mode, ratio_mode_constants),
    ENUM(sunlit_material_type, material_type_constants),
    ENUM(sunlit_fresnel_model, fresnel_model_constants),
    ENUM(sunlit_metal, metal_constants),
    ENUM(sunlit_material_flags, material_flags_constants),
    ENUM(sunlit_texture_colorspace, texture_colorspace_constants),
    ENUM(sunlit_texture_alpha, texture_alpha_constants),
    ENUM(sunlit_texture_interpolation, texture_interpolation_constants),
    ENUM(sunlit_texture_extension, texture_extension_constants),
    ENUM(sunlit_shader_input, shader_input_constants),
    ENUM(sunlit_shader_opcode, shader_opcode_constants),
    ENUM(sunlit_math_operation, math_operation_constants),
    ENUM(sunlit_vector_math_operation, vector_math_operation_constants),
    ENUM(sunlit_blend_mode, blend_mode_constants),
    ENUM(sunlit_attribute_mode, attribute_mode_constants),
    ENUM(sunlit_mesh_attribute_kind, mesh_attribute_kind_constants),
    ENUM(sunlit_bounce_ray, bounce_ray_constants),
    ENUM(sunlit_lamp_type, lamp_type_constants),
    ENUM(sunlit_camera_type, camera_type_constants),
    ENUM(sunlit_sensor_fit, sensor_fit_constants),
    ENUM(sunlit_sampler, sampler_constants),
    ENUM(sunlit_render_state, render_state_constants),
    ENUM(sunlit_pass, pass_constants),
    ENUM(sunlit_id_kind, id_kind_constants),
};

#define LAYOUT_COUNT ((int)(sizeof layouts / sizeof layouts[0]))

static const sunlit__struct_layout *find(const char *type, const char *function)
{
    if (!type) {
        sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: NULL struct name", function);
        return NULL;
    }
    for (int i = 0; i < LAYOUT_COUNT; i++)
        if (strcmp(layouts[i].name, type) == 0)
            return &layouts[i];
    sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                 "%s: \"%s\" is not a public struct of this library (%d are known, e.g. "
                 "\"sunlit_detect_params\")",
                 function, type, LAYOUT_COUNT);
    return NULL;
}

sunlit_status sunlit_struct_layout(const char *type, size_t *size, size_t *min_size,
                                   int *field_count)
{
    const sunlit__struct_layout *layout = find(type, "sunlit_struct_layout");
    if (!layout)
        return SUNLIT_ERROR_INVALID_ARGUMENT;
    if (size)
        *size = layout->size;
    if (min_size)
        *min_size = layout->min_size;
    if (field_count)
        *field_count = layout->field_count;
    return SUNLIT_OK;
}

sunlit_status sunlit_struct_field(const char *type, int index, const char **name,
                                  size_t *offset, size_t *size)
{
    const sunlit__struct_layout *layout = find(type, "sunlit_struct_field");
    if (!layout)
        return SUNLIT_ERROR_INVALID_ARGUMENT;
    if (index < 0 || index >= layout->field_count)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_struct_field: field index %d of %s is outside 0..%d", index,
                            type, layout->field_count - 1);
    const sunlit__field_layout *field = &layout->fields[index];
    if (name)
        *name = field->name;
    if (offset)
        *offset = field->offset;
    if (size)
        *size = field->size;
    return SUNLIT_OK;
}

int sunlit_struct_count(void)
{
    return LAYOUT_COUNT;
}

const char *sunlit_struct_name(int index)
{
    return index >= 0 && index < LAYOUT_COUNT ? layouts[index].name : NULL;
}

sunlit_status sunlit_struct_field_type(const char *type, int index, sunlit_field_kind *kind,
                                       size_t *element_size, size_t *element_count,
                                       const char **enum_name)
{
    const sunlit__struct_layout *layout = find(type, "sunlit_struct_field_type");
    if (!layout)
        return SUNLIT_ERROR_INVALID_ARGUMENT;
    if (index < 0 || index >= layout->field_count)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_struct_field_type: field index %d of %s is outside 0..%d",
                            index, type, layout->field_count - 1);
    const sunlit__field_layout *field = &layout->fields[index];
    if (kind)
        *kind = field->kind;
    if (element_size)
        *element_size = field->element_size;
    if (element_count)
        *element_count = field->element_count;
    if (enum_name)
        *enum_name = field->enum_name;
    return SUNLIT_OK;
}

#define ENUM_COUNT ((int)(sizeof enums / sizeof enums[0]))

static const sunlit__enum_layout *find_enum(const char *type, const char *function)
{
    if (!type) {
        sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: NULL enum name", function);
        return NULL;
    }
    for (int i = 0; i < ENUM_COUNT; i++)
        if (strcmp(enums[i].name, type) == 0)
            return &enums[i];
    sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                 "%s: \"%s\" is not a public enum of this library (%d are known, e.g. "
                 "\"sunlit_status\")",
                 function, type, ENUM_COUNT);
    return NULL;
}

int sunlit_enum_count(void)
{
    return ENUM_COUNT;
}

const char *sunlit_enum_name(int index)
{
    return index >= 0 && index < ENUM_COUNT ? enums[index].name : NULL;
}

sunlit_status sunlit_enum_layout(const char *type, size_t *size, int *constant_count)
{
    const sunlit__enum_layout *layout = find_enum(type, "sunlit_enum_layout");
    if (!layout)
        return SUNLIT_ERROR_INVALID_ARGUMENT;
    if (size)
        *size = layout->size;
    if (constant_count)
        *constant_count = layout->constant_count;
    return SUNLIT_OK;
}

sunlit_status sunlit_enum_constant(const char *type, int index, const char **name,
                                   int64_t *value)
{
    const sunlit__enum_layout *layout = find_enum(type, "sunlit_enum_constant");
    if (!layout)
        return SUNLIT_ERROR_INVALID_ARGUMENT;
    if (index < 0 || index >= layout->constant_count)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_enum_constant: constant index %d of %s is outside 0..%d",
                            index, type, layout->constant_count - 1);
    if (name)
        *name = layout->constants[index].name;
    if (value)
        *value = layout->constants[index].value;
    return SUNLIT_OK;
}
