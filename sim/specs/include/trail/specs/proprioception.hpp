#pragma once
/// The robot's own motion sensing: wheel encoders and a yaw gyro.


namespace trail::specs {

struct ProprioceptionSpec {
  /// Encoder counts per wheel revolution (the reading is quantised to them).
  /// In [16, 1e6].
  double encoder_counts_per_rev{4096};
  /// Gyro white noise (rad/s, one sigma per reading) and the largest bias
  /// (rad/s; each run draws its bias uniformly within +-this). Both in [0, 1].
  double gyro_noise_radps{0.002};
  double gyro_bias_max_radps{0.005};

  void Validate() const;
};

}  // namespace trail::specs
