#pragma once
// Every key of a scenario file, as one visitor over the spec structs: the
// reader (reader.hpp) reads them, the reference (reference.cpp) documents
// them. Private to trail::scenario.

#include <string>

#include "trail/specs/scenario.hpp"

namespace trail::scenario::detail {

using namespace trail::specs;

template <class V>
void DescribeEffects(V& e, CameraEffectsSpec& fx);

// The keys of one item of each list (the documentation reads them too).
template <class V>
void DescribeItem(V& r, worlds::SectionSpec& sec) {
  r("type", sec.type);
  r("length_m", sec.length_m);
  r("material", sec.material);
  r("width_m", sec.width_m);
}
template <class V>
void DescribeItem(V& r, worlds::ObstacleSpec& o) {
  r("type", o.type);
  r("s_m", o.s_m);
  r("lateral_m", o.lateral_m);
  r("yaw_deg", o.yaw_deg);
  r("height_m", o.height_m);
  r("scale", o.scale);
}
template <class V>
void DescribeItem(V& r, worlds::PropSpec& p) {
  r("mesh", p.mesh);
  r("s_m", p.s_m);
  r("lateral_m", p.lateral_m);
  r("yaw_deg", p.yaw_deg);
  r("scale", p.scale);
  r("solid_radius_m", p.solid_radius_m);
  r("solid_height_m", p.solid_height_m);
  r("solid_box_m", p.solid_box_m);
}
// A lidar's keys after its model (which chooses the preset they override).
template <class V>
void DescribeItem(V& r, LidarSpec& l) {
  r("name", l.name);
  r("position_m", l.position_m);
  r("roll_deg", l.roll_deg);
  r("pitch_deg", l.pitch_deg);
  r("yaw_deg", l.yaw_deg);
  r("fov_deg", l.fov_deg);
  r("step_deg", l.step_deg);
  r("min_range_m", l.min_range_m);
  r("max_range_m", l.max_range_m);
  r("rate_hz", l.rate_hz);
  r("noise_sigma_m", l.noise_sigma_m);
  r("noise_fraction", l.noise_fraction);
  r("resolution_m", l.resolution_m);
  r("beam_divergence_mrad", l.beam_divergence_mrad);
}
// A Kinect's keys after its side (which chooses the preset they override).
template <class V>
void DescribeItem(V& r, KinectSpec& k) {
  r("name", k.name);
  r("position_m", k.position_m);
  r("yaw_deg", k.yaw_deg);
  r("pitch_deg", k.pitch_deg);
  r("width", k.width);
  r("height", k.height);
  r("hfov_deg", k.hfov_deg);
  r("min_range_m", k.min_range_m);
  r("max_range_m", k.max_range_m);
  r("baseline_m", k.baseline_m);
  r("disparity_step_px", k.disparity_step_px);
  r("noise_a_m", k.noise_a_m);
  r("noise_b_per_m", k.noise_b_per_m);
  r("noise_z0_m", k.noise_z0_m);
  r("noise_angle_m", k.noise_angle_m);
  r("washout_half_irradiance", k.washout_half_irradiance);
  r("washout_steepness", k.washout_steepness);
  r("interference_dropout", k.interference_dropout);
  r("interference_noise_gain", k.interference_noise_gain);
  r("rate_hz", k.rate_hz);
  r.Section("effects", [&](auto& e) { DescribeEffects(e, k.effects); });
}

template <class V>
void Describe(V& v, worlds::WorldSpec& w) {
  v("seed", w.seed);
  v.Section("terrain", [&](auto& t) {
    t("cell_size_m", w.terrain.cell_size_m);
    t("margin_m", w.terrain.margin_m);
    t("undulation_amplitude_m", w.terrain.undulation_amplitude_m);
    t("undulation_wavelength_m", w.terrain.undulation_wavelength_m);
    t("roughness_amplitude_m", w.terrain.roughness_amplitude_m);
    t("roughness_wavelength_m", w.terrain.roughness_wavelength_m);
    t("max_grade", w.terrain.max_grade);
    t("crests_per_km", w.terrain.crests_per_km);
    t("crest_height_m", w.terrain.crest_height_m);
    t("crest_length_m", w.terrain.crest_length_m);
    t("side_slope_max", w.terrain.side_slope_max);
    t("dropoff_depth_m", w.terrain.dropoff_depth_m);
    t("dropoff_offset_m", w.terrain.dropoff_offset_m);
    t("dropoff_width_m", w.terrain.dropoff_width_m);
    t("dropoff_fraction", w.terrain.dropoff_fraction);
  });
  v.Section("trail", [&](auto& t) {
    t("length_m", w.trail.length_m);
    t("sample_spacing_m", w.trail.sample_spacing_m);
    t("width_mean_m", w.trail.width_mean_m);
    t("width_min_m", w.trail.width_min_m);
    t("width_max_m", w.trail.width_max_m);
    t("width_wavelength_m", w.trail.width_wavelength_m);
    t("curvature_max_per_m", w.trail.curvature_max_per_m);
    t("curvature_wavelength_m", w.trail.curvature_wavelength_m);
    t("straight_start_m", w.trail.straight_start_m);
    t("trough_depth_m", w.trail.trough_depth_m);
    t("border_roughness_m", w.trail.border_roughness_m);
    t("border_raggedness_m", w.trail.border_raggedness_m);
    t("border_ragged_wavelength_m", w.trail.border_ragged_wavelength_m);
    t("straight_runs_per_km", w.trail.straight_runs_per_km);
    t("straight_run_length_m", w.trail.straight_run_length_m);
    t("sharp_turns_per_km", w.trail.sharp_turns_per_km);
    t("sharp_turn_radius_m", w.trail.sharp_turn_radius_m);
    t("sharp_turn_angle_deg", w.trail.sharp_turn_angle_deg);
    t("puddles_per_km", w.trail.puddles_per_km);
    t("mud_patches_per_km", w.trail.mud_patches_per_km);
  });
  v.Section("vegetation", [&](auto& g) {
    g("enabled", w.vegetation.enabled);
    g("tree_band_m", w.vegetation.tree_band_m);
    g("grass_band_m", w.vegetation.grass_band_m);
    const std::pair<const char*, worlds::VegetationSpec*> kinds[] = {
        {"field", &w.vegetation.field}, {"mixed", &w.vegetation.mixed}, {"forest", &w.vegetation.forest},
        {"campus", &w.vegetation.campus}, {"park", &w.vegetation.park}};
    for (const auto& kind : kinds) {
      worlds::VegetationSpec* spec = kind.second;  // (clang 14 cannot capture a structured binding)
      g.Section(kind.first, [&](auto& k) {
        k("trees_per_ha", spec->trees_per_ha);
        k("bushes_per_ha", spec->bushes_per_ha);
        k("grass_tufts_per_m2", spec->grass_tufts_per_m2);
        k("tall_grass_per_m", spec->tall_grass_per_m);
        k("tree_clearance_m", spec->tree_clearance_m);
        k("bush_clearance_m", spec->bush_clearance_m);
        k("hedge_fraction", spec->hedge_fraction);
        k("hedge_offset_m", spec->hedge_offset_m);
        k("verge_width_m", spec->verge_width_m);
        k("leaf_litter_fraction", spec->leaf_litter_fraction);
        k("tread_litter_m", spec->tread_litter_m);
        k("conifer_fraction", spec->conifer_fraction);
      });
    }
  });
  v.Section("bridge", [&](auto& b) {
    b("length_m", w.bridge.length_m);
    b("s_m", w.bridge.s_m);
    b("width_m", w.bridge.width_m);
    b("gully_depth_m", w.bridge.gully_depth_m);
    b("railing_height_m", w.bridge.railing_height_m);
    b("post_spacing_m", w.bridge.post_spacing_m);
  });
  v.Section("obstacle_scatter", [&](auto& o) {
    o("per_km", w.obstacle_scatter.per_km);
    o("min_offset_m", w.obstacle_scatter.min_offset_m);
    o("max_offset_m", w.obstacle_scatter.max_offset_m);
  });
  v("obstacles", w.obstacles);
  v("props", w.props);
  v("season", w.season);
  v("sections", w.sections);
  v("section_length_mean_m", w.section_length_mean_m);
  v.Section("appearance", [&](auto& a) {
    a("texture_contrast", w.appearance.texture_contrast);
    a("tread_contrast", w.appearance.tread_contrast);
    a("crown_openness", w.appearance.crown_openness);
    a("bare_twigs", w.appearance.bare_twigs);
    a("section_blend_m", w.appearance.section_blend_m);
  });
}

template <class V>
void Describe(V& v, LightSpec& l) {
  v("sun_azimuth_deg", l.sun_azimuth_deg);
  v("sun_elevation_deg", l.sun_elevation_deg);
  v("solar_time_h", l.solar_time_h);
  v("day_of_year", l.day_of_year);
  v("latitude_deg", l.latitude_deg);
  v("sky_model", l.sky_model);
  v("turbidity", l.turbidity);
  v("cloud_cover", l.cloud_cover);
  v("sun_intensity", l.sun_intensity);
  v("sky_intensity", l.sky_intensity);
  v("haze_distance_m", l.haze_distance_m);
  v("headlights", l.headlights);
  v("headlight_intensity", l.headlight_intensity);
  v("headlight_half_angle_deg", l.headlight_half_angle_deg);
  v("headlight_pitch_deg", l.headlight_pitch_deg);
  v("headlight_position_m", l.headlight_position_m);
}

template <class V>
void DescribeEffects(V& e, CameraEffectsSpec& fx) {
  e.Section("exposure", [&](auto& x) {
    x("automatic", fx.exposure.automatic);
    x("value", fx.exposure.value);
    x("target_level", fx.exposure.target_level);
    x("delay_frames", fx.exposure.delay_frames);
    x("gain", fx.exposure.gain);
    x("min", fx.exposure.min);
    x("max", fx.exposure.max);
    x("max_shutter_exposure", fx.exposure.max_shutter_exposure);
  });
  e("vignetting", fx.vignetting);
  e("full_well_electrons", fx.full_well_electrons);
  e("read_noise", fx.read_noise);
  e("auto_white_balance", fx.auto_white_balance);
  e("white_balance", fx.white_balance);
  e("white_balance_gain", fx.white_balance_gain);
  e("white_balance_aim", fx.white_balance_aim);
  e("gamma", fx.gamma);
  e("contrast", fx.contrast);
  e("saturation", fx.saturation);
  e("motion_blur", fx.motion_blur);
  e("max_shutter_s", fx.max_shutter_s);
}

template <class V>
void Describe(V& v, CameraSpec& c) {
  v("width", c.width);
  v("height", c.height);
  v("hfov_deg", c.hfov_deg);
  v("position_m", c.position_m);
  v("pitch_deg", c.pitch_deg);
  v("rate_hz", c.rate_hz);
  v("near_m", c.near_m);
  v("far_m", c.far_m);
  v("distortion", c.distortion);
  v.Section("effects", [&](auto& e) { DescribeEffects(e, c.effects); });
}

template <class V>
void Describe(V& v, FisheyeRigSpec& f) {
  v("enabled", f.enabled);
  v.Section("lens", [&](auto& l) {
    l("model", f.lens.model);
    l("width", f.lens.width);
    l("height", f.lens.height);
    l("focal_px", f.lens.focal_px);
    l("cx", f.lens.cx);
    l("cy", f.lens.cy);
    l("fov_deg", f.lens.fov_deg);
    l("kb", f.lens.kb);
    l("pol", f.lens.pol);
  });
  v("position_m", f.position_m);
  v("baseline_m", f.baseline_m);
  v("rate_hz", f.rate_hz);
  v("cube_face_px", f.cube_face_px);
  v("near_m", f.near_m);
  v("far_m", f.far_m);
  v.Section("effects", [&](auto& e) { DescribeEffects(e, f.effects); });
}

template <class V>
void Describe(V& v, RobotSpec& r) {
  v("wheel_radius_m", r.wheel_radius_m);
  v("track_m", r.track_m);
  v("wheelbase_m", r.wheelbase_m);
  v("chassis_mass_kg", r.chassis_mass_kg);
  v("payload_mass_kg", r.payload_mass_kg);
  v("payload_height_m", r.payload_height_m);
  v("wheel_mass_kg", r.wheel_mass_kg);
  v("chassis_size_m", r.chassis_size_m);
  v("wheel_friction", r.wheel_friction);
  v("max_wheel_torque_nm", r.max_wheel_torque_nm);
  v("max_speed_mps", r.max_speed_mps);
  v("max_accel_mps2", r.max_accel_mps2);
  v("max_decel_mps2", r.max_decel_mps2);
  v("skid_track_factor", r.skid_track_factor);
  v("cornering_saturation_rad", r.cornering_saturation_rad);
  v("footprint_m", r.footprint_m);
}

template <class V>
void DescribeLimits(V& l, tracker::TrailStateLimits& t) {
  l("w_min", t.w_min);
  l("w_max", t.w_max);
  l("kappa_max", t.kappa_max);
  l("dx_max", t.dx_max);
  l("theta_max", t.theta_max);
}

template <class V>
void DescribeTextons(V& s, tracker::TextonOptions& t) {
  s("k", t.k);
  s("over_saturated", t.over_saturated);
  s("under_saturated", t.under_saturated);
  s("max_iterations", t.max_iterations);
  s("epsilon", t.epsilon);
}

template <class V>
void Describe(V& v, tracker::TriangleTrackerOptions& t) {
  v("processing_size", t.processing_size);
  v("particles", t.particles);
  v("iterations_per_generation", t.iterations_per_generation);
  v("single_image_iterations", t.single_image_iterations);
  v("sequence_iterations", t.sequence_iterations);
  v("confidence_threshold", t.confidence_threshold);
  v("weight_exponent", t.weight_exponent);
  v("diffusion", t.diffusion);
  v("reinit_fraction", t.reinit_fraction);
  v("seed", t.seed);
  v.Section("textons", [&](auto& s) { DescribeTextons(s, t.textons); });
  v.Section("appearance", [&](auto& s) {
    s("min_neighbour_fraction", t.appearance.min_neighbour_fraction);
    s("min_neighbour_pixels", t.appearance.min_neighbour_pixels);
    s("min_trail_pixels", t.appearance.min_trail_pixels);
  });
  v.Section("prior", [&](auto& s) {
    s("kind", t.prior.kind);
    s("mean", t.prior.mean);
    s("covariance", t.prior.covariance);
  });
}

template <class V>
void Describe(V& v, tracker::ArcTrackerOptions& t) {
  v("particles", t.particles);
  v("d_min", t.d_min);
  v("d_max", t.d_max);
  v("neighbour_width_factor", t.neighbour_width_factor);
  v("diffusion", t.diffusion);
  v("cue_switch_probability", t.cue_switch_probability);
  v("reinit_fraction", t.reinit_fraction);
  v("homogeneity_weight", t.homogeneity_weight);
  v("weight_exponent", t.weight_exponent);
  v("min_region_pixels", t.min_region_pixels);
  v("confidence_threshold", t.confidence_threshold);
  v("processing_size", t.processing_size);
  v("seed", t.seed);
  v("appearance_weight", t.appearance_weight);
  v("structure_weight", t.structure_weight);
  v("structure_scale_m", t.structure_scale_m);
  v("lidar_weight", t.lidar_weight);
  v("obstacle_radius_m", t.obstacle_radius_m);
  v.Section("stereo", [&](auto& st) {
    st("rectified_size", t.stereo.rectified_size);
    st("hfov_deg", t.stereo.hfov_deg);
    st("pitch_deg", t.stereo.pitch_deg);
    st("use_sgbm", t.stereo.use_sgbm);
    st("num_disparities", t.stereo.num_disparities);
    st("block_size", t.stereo.block_size);
    st("body_min", t.stereo.body_min);
    st("body_max", t.stereo.body_max);
    st("cell_m", t.stereo.cell_m);
    st("grid_ahead_m", t.stereo.grid_ahead_m);
    st("grid_half_width_m", t.stereo.grid_half_width_m);
    st("max_range_m", t.stereo.max_range_m);
  });
  v.Section("structure", [&](auto& st) {
    st("intervals", t.structure.intervals);
    st("edge_offset_m", t.structure.edge_offset_m);
    st("min_valid_fraction", t.structure.min_valid_fraction);
  });
  v.Section("limits", [&](auto& l) { DescribeLimits(l, t.limits); });
  v.Section("textons", [&](auto& s) { DescribeTextons(s, t.textons); });
  v.Section("ground", [&](auto& g) {
    g("max_range_m", t.ground.max_range_m);
    g("forward_half_only", t.ground.forward_half_only);
    g("body_min", t.ground.body_min);
    g("body_max", t.ground.body_max);
  });
}

template <class V>
void Describe(V& v, tracker::KinectTrackerOptions& t) {
  v("particles", t.particles);
  v("d_min", t.d_min);
  v("d_max", t.d_max);
  v("neighbour_width_factor", t.neighbour_width_factor);
  v("diffusion", t.diffusion);
  v("reinit_fraction", t.reinit_fraction);
  v("homogeneity_weight", t.homogeneity_weight);
  v("height_weight", t.height_weight);
  v("normal_weight", t.normal_weight);
  v("height_scale_m", t.height_scale_m);
  v("normal_scale", t.normal_scale);
  v("automatic_weighting", t.automatic_weighting);
  v("appearance_weight", t.appearance_weight);
  v("structure_weight", t.structure_weight);
  v("weight_exponent", t.weight_exponent);
  v("min_region_cells", t.min_region_cells);
  v("min_visible_fraction", t.min_visible_fraction);
  v("confidence_threshold", t.confidence_threshold);
  v("seed", t.seed);
  v.Section("weighting", [&](auto& w) {
    w("depth_low", t.weighting.depth_low);
    w("depth_high", t.weighting.depth_high);
    w("exposed_low", t.weighting.exposed_low);
    w("exposed_high", t.weighting.exposed_high);
  });
  v.Section("map", [&](auto& m) {
    m("cell_m", t.map.cell_m);
    m("x_min_m", t.map.x_min_m);
    m("x_max_m", t.map.x_max_m);
    m("y_max_m", t.map.y_max_m);
    m("processing_size", t.map.processing_size);
    m("height_window_m", t.map.height_window_m);
    m("normal_window_m", t.map.normal_window_m);
    m("normal_neighbours", t.map.normal_neighbours);
    m("normal_search", t.map.normal_search);
    m("normal_window_px", t.map.normal_window_px);
    m("min_window_points", t.map.min_window_points);
    m("max_height_m", t.map.max_height_m);
    m("threads", t.map.threads);
    m("dark_level", t.map.dark_level);
    m("bright_level", t.map.bright_level);
  });
  v.Section("limits", [&](auto& l) { DescribeLimits(l, t.limits); });
  v.Section("textons", [&](auto& s) { DescribeTextons(s, t.textons); });
}

template <class V>
void Describe(V& v, tracker::PlannerOptions& p) {
  v("speed_mps", p.speed_mps);
  v("lookahead_m", p.lookahead_m);
  v("max_range_m", p.max_range_m);
  v("max_turn_rate_radps", p.max_turn_rate_radps);
  v("full_speed_confidence", p.full_speed_confidence);
  v("min_speed_fraction", p.min_speed_fraction);
  v("clearance_half_width_m", p.clearance_half_width_m);
  v("stop_distance_m", p.stop_distance_m);
  v("edge_tolerance_m", p.edge_tolerance_m);
  v("avoid_lidar_obstacles", p.avoid_lidar_obstacles);
}

template <class V>
void Describe(V& v, RunSpec& r) {
  v("physics_rate_hz", r.physics_rate_hz);
  v("command_latency_s", r.command_latency_s);
  v("max_time_s", r.max_time_s);
  v("start_s_m", r.start_s_m);
  v("off_trail_margin_m", r.off_trail_margin_m);
  v("no_progress_time_s", r.no_progress_time_s);
  v("no_progress_distance_m", r.no_progress_distance_m);
  v("lost_time_s", r.lost_time_s);
  v("end_margin_m", r.end_margin_m);
  v("tip_over_deg", r.tip_over_deg);
  v("overlay_every_s", r.overlay_every_s);
  v("record_scans", r.record_scans);
  v("video", r.video);
  v("record", r.record);
  v("mode", r.mode);
  v("distance_m", r.distance_m);
  v("restart_advance_m", r.restart_advance_m);
  v("max_interventions", r.max_interventions);
  v("settle_s", r.settle_s);
}

// Every key of a scenario file (`include` is read before).
template <class V>
void DescribeScenario(V& top, Scenario& s) {
  top("name", s.name);
  top("seed", s.seed);
  top.Section("world", [&](auto& v) { Describe(v, s.world); });
  top.Section("light", [&](auto& v) { Describe(v, s.light); });
  top.Section("camera", [&](auto& v) { Describe(v, s.camera); });
  top.Section("fisheye", [&](auto& v) { Describe(v, s.fisheye); });
  top("kinects", s.kinects);
  top("lidars", s.lidars);
  top.Section("robot", [&](auto& v) { Describe(v, s.robot); });
  top.Section("proprioception", [&](auto& v) {
    v("encoder_counts_per_rev", s.proprioception.encoder_counts_per_rev);
    v("gyro_noise_radps", s.proprioception.gyro_noise_radps);
    v("gyro_bias_max_radps", s.proprioception.gyro_bias_max_radps);
  });
  top.Section("tracker", [&](auto& v) {
    v("kind", s.tracker_kind);
    v("rate_hz", s.tracker_rate_hz);
    Describe(v, s.tracker);
    v.Section("arc", [&](auto& a) { Describe(a, s.arc_tracker); });
    v.Section("kinect", [&](auto& k) { Describe(k, s.kinect_tracker); });
  });
  top.Section("planner", [&](auto& v) { Describe(v, s.planner); });
  top.Section("robot_software", [&](auto& v) {
    v("plugin", s.robot_software.plugin);
    v("python", s.robot_software.python);
    v("config", s.robot_software.config);
  });
  top.Section("run", [&](auto& v) { Describe(v, s.run); });
  top.Section("population", [&](auto& v) {
    v("worlds", s.population.worlds);
    v("first_seed", s.population.first_seed);
    v("pass_fraction", s.population.pass_fraction);
  });
  top("expect", s.expect);
}


}  // namespace trail::scenario::detail
