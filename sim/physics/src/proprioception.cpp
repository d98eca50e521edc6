#include "trail/physics/proprioception.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace trail::physics {

Odometry::Odometry(const RobotSpec& robot, const ProprioceptionSpec& spec, const Pose2& start)
    : robot_(robot), rad_per_count_(2.0 * std::numbers::pi / spec.encoder_counts_per_rev), pose_(start) {
  spec.Validate();
}

double Odometry::Quantise(double angle) const { return std::floor(angle / rad_per_count_) * rad_per_count_; }

void Odometry::Update(const std::array<double, 4>& wheel_angles_rad) {
  std::array<double, 4> now{};
  for (int w = 0; w < 4; ++w) now[w] = Quantise(wheel_angles_rad[w]);
  if (first_) {
    last_ = now;
    first_ = false;
    return;
  }
  // Hinge angles wrap at +-pi: take each change the short way round.
  std::array<double, 4> d{};
  for (int w = 0; w < 4; ++w) d[w] = std::remainder(now[w] - last_[w], 2.0 * std::numbers::pi);
  last_ = now;
  const double r = robot_.wheel_radius_m;
  const double left = 0.5 * (d[0] + d[2]) * r, right = 0.5 * (d[1] + d[3]) * r;
  const double ds = 0.5 * (left + right);
  const double dyaw = (right - left) / (robot_.track_m * robot_.skid_track_factor);
  const double mid = pose_.yaw + 0.5 * dyaw;
  pose_.x += ds * std::cos(mid);
  pose_.y += ds * std::sin(mid);
  pose_.yaw += dyaw;
  distance_ += std::abs(ds);
}

Gyro::Gyro(const ProprioceptionSpec& spec, std::uint64_t seed)
    : rng_(seed), noise_(spec.gyro_noise_radps), bias_(0) {
  spec.Validate();
  bias_ = rng_.Uniform(-spec.gyro_bias_max_radps, spec.gyro_bias_max_radps);
}

double Gyro::Read(double true_yaw_rate_radps) { return true_yaw_rate_radps + bias_ + noise_ * rng_.Normal(); }

}  // namespace trail::physics
