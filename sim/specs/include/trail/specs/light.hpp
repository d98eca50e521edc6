#pragma once
/// The scene's light: the sun's place (given, or from solar time, day and
/// latitude), the sky model, haze, the exposure and the robot's headlights.

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <utility>

namespace trail::specs {

/// Where the sun's and the sky's light come from (`light.sky_model`).
enum class SkyModel {
  kManual,    ///< "manual": sun_intensity, sky_intensity and a zenith-horizon gradient as given
  kPreetham,  ///< "preetham": the Preetham, Shirley and Smits daylight model
};
std::string_view Name(SkyModel model);

/// Sun and sky. The sun stands where azimuth and elevation say, or where
/// the date, the solar time and the latitude put it. Its and the sky's
/// intensities are given (sky_model manual), or follow from the sun's
/// elevation, the air's turbidity and the cloud cover (sky_model preetham:
/// the Preetham-Shirley-Smits daylight model for the sky's colour and
/// brightness in every direction, Kasten-Young air mass for the sun's,
/// twilight dimming a decade per 3 degrees below the horizon to starlight).
struct LightSpec {
  /// Sun azimuth (deg), clockwise from north (+y), east = 90. In [-360, 360].
  double sun_azimuth_deg{135.0};
  /// Sun elevation above the horizon (deg). In [-90, 90].
  double sun_elevation_deg{45.0};
  /// When >= 0: local solar time (h, in [0, 24)) on day_of_year at
  /// latitude_deg sets the sun's azimuth and elevation instead.
  double solar_time_h{-1.0};
  /// Day of the year, in [1, 366]; latitude (deg, north +), in [-90, 90].
  int day_of_year{172};
  double latitude_deg{40.0};
  /// manual (the intensities below) or preetham (derived).
  SkyModel sky_model{SkyModel::kManual};
  /// Atmospheric turbidity for the preetham model, in [2, 10] (2: very
  /// clear, 3: clear, 6: hazy); cloud cover in [0, 1] (1: overcast, no
  /// direct sun, a grey sky).
  double turbidity{3.0};
  double cloud_cover{0.0};
  /// Irradiance of the sun relative to a clear noon. In [0, 10]. (manual)
  double sun_intensity{1.0};
  /// Irradiance of the sky dome relative to a clear noon. In [0, 10]. (manual)
  double sky_intensity{0.45};
  /// Exposure (scene radiance to sensor value) of a Render call given none;
  /// a camera's own exposure is in CameraSpec::effects. In (0, 100].
  double exposure{1.6};
  /// Distance (m) at which haze has taken 63 % of the colour. In [1, 1e5].
  double haze_distance_m{350.0};
  /// The robot's headlights (for night runs): a beam from headlight_position_m
  /// (vehicle frame) pitched headlight_pitch_deg down, full within
  /// headlight_half_angle_deg / 2 of its axis and gone at the half angle;
  /// irradiance headlight_intensity at 1 m on its axis (1 = a clear noon
  /// sun), falling as 1 / r^2. Intensity in [0, 10], half angle in (0, 90],
  /// pitch in [-45, 90].
  bool headlights{false};
  double headlight_intensity{0.3};
  double headlight_half_angle_deg{35.0};
  double headlight_pitch_deg{10.0};
  Eigen::Vector3d headlight_position_m{0.65, 0.0, 0.6};

  void Validate() const;
  /// Unit vector towards the sun in the world frame (x east, y north, z up).
  Eigen::Vector3d SunDirection() const;
  /// Azimuth and elevation (deg) of the sun, as given or from the solar time.
  std::pair<double, double> SunAzimuthElevation() const;
};

}  // namespace trail::specs
