/*
 * layouts.c — the layout of every public struct as this library was
 * compiled (sizeof, minimum size, and each field's offsetof and sizeof), for
 * bindings to check their mirrors against (sunlit_struct_layout;
 * addon/sunlit/native.py refuses to load on any difference).
 *
 * The table lists the fields in declaration order. tests/py/header_structs.py
 * prints it from the header, and tests/py/test_struct_layouts.py fails when
 * the header holds a struct or a field this table lacks.
 */
#include "core.h"

#include <stddef.h>
#include <string.h>

typedef struct sunlit__field_layout {
    const char *name;
    size_t offset;
    size_t size;
} sunlit__field_layout;

typedef struct sunlit__struct_layout {
    const char *name;
    size_t size;
    size_t min_size;
    const sunlit__field_layout *fields;
    int field_count;
} sunlit__struct_layout;

#define FIELD(type, field) {#field, offsetof(type, field), sizeof(((type *)0)->field)}
#define STRUCT(type, fields) \
    {#type, sizeof(type), SUNLIT__MIN_SIZE(type), fields, (int)(sizeof fields / sizeof fields[0])}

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
    FIELD(sunlit_detect_params, fill),
    FIELD(sunlit_detect_params, clip_tolerance),
};
static const sunlit__field_layout source_fields[] = {
    FIELD(sunlit_source, size),
    FIELD(sunlit_source, direction),
    FIELD(sunlit_source, elevation_deg),
    FIELD(sunlit_source, azimuth_deg),
    FIELD(sunlit_source, angular_radius_deg),
    FIELD(sunlit_source, solid_angle_sr),
    FIELD(sunlit_source, pixels),
    FIELD(sunlit_source, irradiance_rgb),
    FIELD(sunlit_source, illuminance_normal_lx),
    FIELD(sunlit_source, illuminance_h_lx),
    FIELD(sunlit_source, peak_luminance),
    FIELD(sunlit_source, clipped),
    FIELD(sunlit_source, disc_radius_deg),
    FIELD(sunlit_source, region_radius_deg),
    FIELD(sunlit_source, is_sun),
    FIELD(sunlit_source, colour_plausible),
    FIELD(sunlit_source, daylight_rgb),
    FIELD(sunlit_source, colour_duv),
};
static const sunlit__field_layout analysis_fields[] = {
    FIELD(sunlit_analysis, size),
    FIELD(sunlit_analysis, width),
    FIELD(sunlit_analysis, height),
    FIELD(sunlit_analysis, nits_per_unit),
    FIELD(sunlit_analysis, nits_source),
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
    FIELD(sunlit_analysis, verdict),
    FIELD(sunlit_analysis, warnings),
    FIELD(sunlit_analysis, clamped_pixels),
    FIELD(sunlit_analysis, implied_nits_per_unit),
};
static const sunlit__field_layout daylight_fields[] = {
    FIELD(sunlit_daylight, size),
    FIELD(sunlit_daylight, sun_elevation_deg),
    FIELD(sunlit_daylight, day_of_year),
    FIELD(sunlit_daylight, condition),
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
    FIELD(sunlit_sky_render_params, condition),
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
    FIELD(sunlit_sky_render_info, sun_direction_image),
    FIELD(sunlit_sky_render_info, sun_pixels),
    FIELD(sunlit_sky_render_info, map_sun_irradiance_lx),
};
static const sunlit__field_layout brdf_model_params_fields[] = {
    FIELD(sunlit_brdf_model_params, size),
    FIELD(sunlit_brdf_model_params, model),
    FIELD(sunlit_brdf_model_params, albedo_rgb),
    FIELD(sunlit_brdf_model_params, roughness),
    FIELD(sunlit_brdf_model_params, ior_n),
    FIELD(sunlit_brdf_model_params, ior_k),
    FIELD(sunlit_brdf_model_params, ior),
    FIELD(sunlit_brdf_model_params, coat_ior),
    FIELD(sunlit_brdf_model_params, coat_roughness),
    FIELD(sunlit_brdf_model_params, flake_rgb),
    FIELD(sunlit_brdf_model_params, flake_rgb_far),
    FIELD(sunlit_brdf_model_params, flake_roughness),
    FIELD(sunlit_brdf_model_params, flake_weight),
    FIELD(sunlit_brdf_model_params, pearlescent),
};
static const sunlit__field_layout material_params_fields[] = {
    FIELD(sunlit_material_params, size),
    FIELD(sunlit_material_params, type),
    FIELD(sunlit_material_params, color_rgb),
    FIELD(sunlit_material_params, tint_rgb),
    FIELD(sunlit_material_params, roughness),
    FIELD(sunlit_material_params, ior),
    FIELD(sunlit_material_params, ior_n),
    FIELD(sunlit_material_params, ior_k),
    FIELD(sunlit_material_params, fresnel_schlick),
    FIELD(sunlit_material_params, base),
    FIELD(sunlit_material_params, second),
    FIELD(sunlit_material_params, mix_weight),
    FIELD(sunlit_material_params, table),
    FIELD(sunlit_material_params, emission_rgb),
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
    FIELD(sunlit_material_params, reflection_tint_rgb),
    FIELD(sunlit_material_params, bump_shadowing),
    FIELD(sunlit_material_params, tangent_input),
    FIELD(sunlit_material_params, anisotropy_aspect),
    FIELD(sunlit_material_params, anisotropic_rotation),
    FIELD(sunlit_material_params, node_normal_input),
};
static const sunlit__field_layout material_sample_fields[] = {
    FIELD(sunlit_material_sample, size),
    FIELD(sunlit_material_sample, wi),
    FIELD(sunlit_material_sample, weight),
    FIELD(sunlit_material_sample, pdf_w),
    FIELD(sunlit_material_sample, flags),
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
    FIELD(sunlit_sun_day, kind),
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
    FIELD(sunlit_time_zone_offset, abbreviation),
    FIELD(sunlit_time_zone_offset, kind),
};
static const sunlit__field_layout scene_class_fields[] = {
    FIELD(sunlit_scene_class, size),
    FIELD(sunlit_scene_class, kind),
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
    FIELD(sunlit_compensation_params, ratio_mode),
    FIELD(sunlit_compensation_params, fixed_ratio),
    FIELD(sunlit_compensation_params, sun_index),
    FIELD(sunlit_compensation_params, day_of_year),
    FIELD(sunlit_compensation_params, condition),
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
    FIELD(sunlit_compensation, scene_kind),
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
    FIELD(sunlit_sky_type_fit, rms_log_error),
    FIELD(sunlit_sky_type_fit, zenith_map_value),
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
    FIELD(sunlit_reconstruction_params, condition),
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
    FIELD(sunlit_reconstruction, scene_kind),
    FIELD(sunlit_reconstruction, scene_confidence),
    FIELD(sunlit_reconstruction, sun_position_mismatch_deg),
};
static const sunlit__field_layout environment_params_fields[] = {
    FIELD(sunlit_environment_params, size),
    FIELD(sunlit_environment_params, rotation),
    FIELD(sunlit_environment_params, strength),
    FIELD(sunlit_environment_params, use_extraction),
    FIELD(sunlit_environment_params, source_scale),
    FIELD(sunlit_environment_params, interpolation),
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
    FIELD(sunlit_environment_light, direction),
    FIELD(sunlit_environment_light, irradiance_rgb),
    FIELD(sunlit_environment_light, cone_half_angle_deg),
    FIELD(sunlit_environment_light, solid_angle_sr),
    FIELD(sunlit_environment_light, radiance_rgb),
    FIELD(sunlit_environment_light, power),
    FIELD(sunlit_environment_light, source_index),
    FIELD(sunlit_environment_light, is_sun),
};
static const sunlit__field_layout mesh_params_fields[] = {
    FIELD(sunlit_mesh_params, size),
    FIELD(sunlit_mesh_params, vertex_count),
    FIELD(sunlit_mesh_params, positions),
    FIELD(sunlit_mesh_params, triangle_count),
    FIELD(sunlit_mesh_params, indices),
    FIELD(sunlit_mesh_params, normal_mode),
    FIELD(sunlit_mesh_params, normals),
    FIELD(sunlit_mesh_params, uv_mode),
    FIELD(sunlit_mesh_params, uvs),
    FIELD(sunlit_mesh_params, material_indices),
    FIELD(sunlit_mesh_params, material),
    FIELD(sunlit_mesh_params, attribute_count),
    FIELD(sunlit_mesh_params, attributes),
    FIELD(sunlit_mesh_params, texspace_location),
    FIELD(sunlit_mesh_params, texspace_size),
};
static const sunlit__field_layout mesh_attribute_fields[] = {
    FIELD(sunlit_mesh_attribute, size),
    FIELD(sunlit_mesh_attribute, name),
    FIELD(sunlit_mesh_attribute, kind),
    FIELD(sunlit_mesh_attribute, components),
    FIELD(sunlit_mesh_attribute, mode),
    FIELD(sunlit_mesh_attribute, data),
};
static const sunlit__field_layout texture_params_fields[] = {
    FIELD(sunlit_texture_params, size),
    FIELD(sunlit_texture_params, path),
    FIELD(sunlit_texture_params, width),
    FIELD(sunlit_texture_params, height),
    FIELD(sunlit_texture_params, channels),
    FIELD(sunlit_texture_params, bits_per_channel),
    FIELD(sunlit_texture_params, pixels),
    FIELD(sunlit_texture_params, colorspace),
    FIELD(sunlit_texture_params, alpha),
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
    FIELD(sunlit_shader_op, in),
    FIELD(sunlit_shader_op, resource),
    FIELD(sunlit_shader_op, constant),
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
    FIELD(sunlit_shading_point, position),
    FIELD(sunlit_shading_point, normal),
    FIELD(sunlit_shading_point, geometric_normal),
    FIELD(sunlit_shading_point, incoming),
    FIELD(sunlit_shading_point, uv),
    FIELD(sunlit_shading_point, object_position),
    FIELD(sunlit_shading_point, generated),
    FIELD(sunlit_shading_point, object_normal),
    FIELD(sunlit_shading_point, backfacing),
    FIELD(sunlit_shading_point, attributes),
    FIELD(sunlit_shading_point, tangents),
};
static const sunlit__field_layout lamp_params_fields[] = {
    FIELD(sunlit_lamp_params, size),
    FIELD(sunlit_lamp_params, type),
    FIELD(sunlit_lamp_params, lamp_to_world),
    FIELD(sunlit_lamp_params, color_rgb),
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
    FIELD(sunlit_scene_info, bounds_min),
    FIELD(sunlit_scene_info, bounds_max),
    FIELD(sunlit_scene_info, committed),
};
static const sunlit__field_layout camera_params_fields[] = {
    FIELD(sunlit_camera_params, size),
    FIELD(sunlit_camera_params, type),
    FIELD(sunlit_camera_params, camera_to_world),
    FIELD(sunlit_camera_params, focal_length_mm),
    FIELD(sunlit_camera_params, sensor_width_mm),
    FIELD(sunlit_camera_params, sensor_height_mm),
    FIELD(sunlit_camera_params, sensor_fit),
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
    FIELD(sunlit_render_params, sampler),
};
static const sunlit__field_layout render_progress_fields[] = {
    FIELD(sunlit_render_progress, size),
    FIELD(sunlit_render_progress, state),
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
    FIELD(sunlit_render_stats, energy_by_depth),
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
    STRUCT(sunlit_material_params, material_params_fields),
    STRUCT(sunlit_material_sample, material_sample_fields),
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
    STRUCT(sunlit_environment_params, environment_params_fields),
    STRUCT(sunlit_environment_info, environment_info_fields),
    STRUCT(sunlit_environment_light, environment_light_fields),
    STRUCT(sunlit_mesh_params, mesh_params_fields),
    STRUCT(sunlit_mesh_attribute, mesh_attribute_fields),
    STRUCT(sunlit_texture_params, texture_params_fields),
    STRUCT(sunlit_texture_info, texture_info_fields),
    STRUCT(sunlit_shader_op, shader_op_fields),
    STRUCT(sunlit_shader_program, shader_program_fields),
    STRUCT(sunlit_shading_point, shading_point_fields),
    STRUCT(sunlit_lamp_params, lamp_params_fields),
    STRUCT(sunlit_scene_info, scene_info_fields),
    STRUCT(sunlit_camera_params, camera_params_fields),
    STRUCT(sunlit_render_params, render_params_fields),
    STRUCT(sunlit_render_progress, render_progress_fields),
    STRUCT(sunlit_render_stats, render_stats_fields),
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
