// The sun's place and the daylight: solar geometry, the Preetham, Shirley
// and Smits (1999) sky, Kasten-Young air mass, twilight.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "trail/common/angles.hpp"
#include "trail/render/renderer.hpp"

namespace trail::render {
namespace {

using common::kPi;
using common::kDeg;

// The manual model's colours (per unit of sky intensity 0.45).
const Eigen::Vector3d kSunBase(1.0, 0.96, 0.88);
const Eigen::Vector3d kAmbientBase(0.55, 0.68, 0.95);
const Eigen::Vector3d kZenithBase(0.16, 0.32, 0.70);
const Eigen::Vector3d kHorizonBase(0.62, 0.72, 0.85);

double Luminance(const Eigen::Vector3d& c) { return 0.2126 * c.x() + 0.7152 * c.y() + 0.0722 * c.z(); }

// Kasten and Young (1989) relative air mass at elevation el (deg).
double AirMass(double el_deg) {
  const double el = std::max(el_deg, 0.0);
  return 1.0 / (std::sin(el * kDeg) + 0.50572 * std::pow(el + 6.07995, -1.6364));
}

// Direct normal irradiance through `am` air masses (Meinel's fit), and per
// colour channel the reddening of a low sun (Rayleigh scattering grows as
// the inverse fourth power of wavelength: blue goes first).
double DirectNormal(double am) { return std::pow(0.7, std::pow(am, 0.678)); }

struct Perez {
  double A, B, C, D, E;
  double F(double cos_theta, double gamma) const {
    return (1 + A * std::exp(B / std::max(cos_theta, 0.01))) * (1 + C * std::exp(D * gamma) + E * std::cos(gamma) * std::cos(gamma));
  }
};

Eigen::Vector3d XyYToRgb(double x, double y, double Y) {
  if (y <= 0) return Eigen::Vector3d::Zero();
  const double X = x * Y / y, Z = (1 - x - y) * Y / y;
  return Eigen::Vector3d(3.2406 * X - 1.5372 * Y - 0.4986 * Z, -0.9689 * X + 1.8758 * Y + 0.0415 * Z,
                         0.0557 * X - 0.2040 * Y + 1.0570 * Z)
      .cwiseMax(0.0);
}

// The Preetham sky of turbidity T with the sun theta_s from the zenith:
// Perez coefficients and zenith values (the paper's fits).
struct Preetham {
  Perez Y, x, y;
  double Yz, xz, yz, theta_s;
  Preetham(double T, double theta_s_in) : theta_s(std::min(theta_s_in, 0.5 * kPi - 1e-3)) {
    Y = {0.1787 * T - 1.4630, -0.3554 * T + 0.4275, -0.0227 * T + 5.3251, 0.1206 * T - 2.5771, -0.0670 * T + 0.3703};
    x = {-0.0193 * T - 0.2592, -0.0665 * T + 0.0008, -0.0004 * T + 0.2125, -0.0641 * T - 0.8989, -0.0033 * T + 0.0452};
    y = {-0.0167 * T - 0.2608, -0.0950 * T + 0.0092, -0.0079 * T + 0.2102, -0.0441 * T - 1.6537, -0.0109 * T + 0.0529};
    const double ts = theta_s, t2 = ts * ts, t3 = t2 * ts;
    const double chi = (4.0 / 9.0 - T / 120.0) * (kPi - 2 * ts);
    Yz = (4.0453 * T - 4.9710) * std::tan(chi) - 0.2155 * T + 2.4192;
    xz = T * T * (0.00166 * t3 - 0.00375 * t2 + 0.00209 * ts) + T * (-0.02903 * t3 + 0.06377 * t2 - 0.03202 * ts + 0.00394) +
         (0.11693 * t3 - 0.21196 * t2 + 0.06052 * ts + 0.25886);
    yz = T * T * (0.00275 * t3 - 0.00610 * t2 + 0.00317 * ts) + T * (-0.04214 * t3 + 0.08970 * t2 - 0.04153 * ts + 0.00516) +
         (0.15346 * t3 - 0.26756 * t2 + 0.06670 * ts + 0.26688);
  }
  // Linear RGB (relative) towards d, the sun towards s.
  Eigen::Vector3d Rgb(const Eigen::Vector3d& d, const Eigen::Vector3d& s) const {
    const double cos_theta = std::max(d.z(), 0.0);
    const double gamma = std::acos(std::clamp(d.dot(s), -1.0, 1.0));
    const double lum = Yz * Y.F(cos_theta, gamma) / Y.F(1.0, theta_s);
    const double cx = xz * x.F(cos_theta, gamma) / x.F(1.0, theta_s);
    const double cy = yz * y.F(cos_theta, gamma) / y.F(1.0, theta_s);
    return XyYToRgb(cx, cy, lum);
  }
};

// The cloud deck: a layer 1.5 km up whose cover is fractal value noise
// over the ground plane (five octaves, the broadest 4 km across: clouds of
// about 1-2 km with ragged edges of tens of metres), cloud where the noise
// exceeds the level that leaves the share `cloud_cover` of the deck covered.
constexpr double kDeckKm = 1.5;
constexpr double kBroadestKm = 4.0;
constexpr int kOctaves = 5;
// The noise above the threshold that makes a cloud opaque (its soft edge).
constexpr double kEdge = 0.15;
// A cube map texel's angle at a face's centre (rad): 90 degrees over its
// texels, rounded.
constexpr double kTexelRad = 0.0082;
static_assert(kTexelRad - 0.5 * std::numbers::pi / kSkyCubeTexels < 1e-4 &&
              0.5 * std::numbers::pi / kSkyCubeTexels - kTexelRad < 1e-4);

double CloudHash(std::int64_t x, std::int64_t y) {
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9e3779b97f4a7c15ull ^ static_cast<std::uint64_t>(y) * 0xc2b2ae3d27d4eb4full;
  h ^= h >> 31;
  h *= 0xbf58476d1ce4e5b9ull;
  h ^= h >> 29;
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

double ValueNoise(double px, double py) {
  const double ix = std::floor(px), iy = std::floor(py);
  auto fade = [](double f) { return f * f * (3 - 2 * f); };
  const double fx = fade(px - ix), fy = fade(py - iy);
  const auto x = static_cast<std::int64_t>(ix), y = static_cast<std::int64_t>(iy);
  const double a = CloudHash(x, y) + (CloudHash(x + 1, y) - CloudHash(x, y)) * fx;
  const double b = CloudHash(x, y + 1) + (CloudHash(x + 1, y + 1) - CloudHash(x, y + 1)) * fx;
  return a + (b - a) * fy;
}

// The deck's noise at p (in cycles of the broadest octave), octaves whose
// wavelength is below four times `footprint` (cycles) faded to their mean (the cube
// map's texels would alias them); in [0, 1], mean 0.5.
double DeckNoise(Eigen::Vector2d p, double footprint) {
  // Each octave turned by 37 degrees against the last, the first by 17
  // against the world's axes (no lattice rows along the trail's grid).
  const double c = std::cos(37 * kDeg), s = std::sin(37 * kDeg);
  p = Eigen::Vector2d(std::cos(17 * kDeg) * p.x() - std::sin(17 * kDeg) * p.y(),
                      std::sin(17 * kDeg) * p.x() + std::cos(17 * kDeg) * p.y());
  double sum = 0, norm = 0, amplitude = 1, wavelength = 1;
  for (int k = 0; k < kOctaves; ++k) {
    const double keep = std::clamp(2.0 - 4.0 * footprint / wavelength, 0.0, 1.0);
    sum += amplitude * (0.5 + keep * (ValueNoise(p.x(), p.y()) - 0.5));
    norm += amplitude;
    p = Eigen::Vector2d(c * p.x() - s * p.y(), s * p.x() + c * p.y()) * 2.0 + Eigen::Vector2d(13.7, 5.3);
    amplitude *= 0.5;
    wavelength *= 0.5;
  }
  return sum / norm;
}

// The noise level above which the share `cover` of the deck is cloud: its
// quantile over a lattice of 256^2 places off the noise's own lattice.
double CloudThreshold(double cover) {
  static const std::vector<double> sorted = [] {
    std::vector<double> v;
    constexpr int n = 256;
    v.reserve(n * n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) v.push_back(DeckNoise(Eigen::Vector2d(0.37 * i + 0.11, 0.37 * j + 0.23), 0.0));
    std::sort(v.begin(), v.end());
    return v;
  }();
  if (cover <= 0) return 2.0;
  if (cover >= 1) return -1.0;
  return sorted[std::min(sorted.size() - 1, static_cast<size_t>((1 - cover) * static_cast<double>(sorted.size())))];
}

// Cosine-weighted mean of the sky over the upper hemisphere (the light on
// an upward surface, over pi).
Eigen::Vector3d HemisphereMean(const Preetham& p, const Eigen::Vector3d& s) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double weight = 0;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 24; ++j) {
      const double el = (i + 0.5) / 12.0 * 0.5 * kPi, az = (j + 0.5) / 24.0 * 2 * kPi;
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const double w = std::sin(el) * std::cos(el);  // cos(theta) dOmega
      sum += w * p.Rgb(d, s);
      weight += w;
    }
  return sum / weight;
}

}  // namespace

SkyLight ResolveLight(const LightSpec& light, std::uint64_t seed) {
  SkyLight out;
  out.sun_dir = light.SunDirection();
  const double el = light.SunAzimuthElevation().second;
  // The sun fades out over its last ~11 degrees (the manual model's ramp).
  const double fade = std::clamp(5.0 * out.sun_dir.z(), 0.0, 1.0);
  if (light.sky_model == specs::SkyModel::kManual) {
    out.sun_intensity = light.sun_intensity;
    out.sky_intensity = light.sky_intensity;
    out.sun_rgb = kSunBase * light.sun_intensity * fade;
    out.ambient_rgb = kAmbientBase * light.sky_intensity;
    out.zenith_rgb = kZenithBase * (light.sky_intensity / 0.45);
    out.horizon_rgb = kHorizonBase * (light.sky_intensity / 0.45);
    return out;
  }
  out.preetham = true;
  const double T = light.turbidity, c = light.cloud_cover;
  // The reference: a clear sky (T = 3) with the sun 50 degrees up is the
  // manual model's default (sun 1, sky 0.45).
  const Eigen::Vector3d s_ref(0, std::cos(50 * kDeg), std::sin(50 * kDeg));
  const Preetham ref(3.0, 40 * kDeg);
  const double ref_lum = Luminance(HemisphereMean(ref, s_ref));
  out.sky_scale = Luminance(kAmbientBase) * 0.45 / ref_lum;
  // The sky's shape is the model's with the sun at the horizon at most;
  // below, it dims a decade per 3 degrees (civil twilight ends at -6:
  // 1 %; nautical at -12: 1e-4) and turns blue, down to starlight.
  Eigen::Vector3d s_model = out.sun_dir;
  if (s_model.z() < 0.02) s_model = Eigen::Vector3d(s_model.x(), s_model.y(), 0.0).normalized() * std::sqrt(1 - 0.02 * 0.02) + Eigen::Vector3d(0, 0, 0.02);
  const Preetham sky(T, std::acos(std::clamp(s_model.z(), -1.0, 1.0)));
  const double twilight = el >= 0 ? 1.0 : std::max(std::pow(10.0, el / 3.0), 1e-5);
  out.twilight_rgb = (el >= 0 ? Eigen::Vector3d(1, 1, 1)
                              : Eigen::Vector3d(1, 1, 1).cwiseProduct(Eigen::Vector3d(0.75, 0.85, 1.25))) *
                     twilight;
  // Clouds: the direct beam goes; the sky first brightens, then darkens
  // and greys (a full overcast passes about a third of a clear day's light).
  const double cloud_sky = 1.0 + 0.4 * c - 0.6 * c * c;
  out.cloud = c;
  out.sky_scale *= cloud_sky;
  const Eigen::Vector3d mean = HemisphereMean(sky, s_model);
  const Eigen::Vector3d grey = Eigen::Vector3d::Constant(Luminance(mean));
  out.ambient_rgb = ((1 - c) * mean + c * grey).cwiseProduct(out.twilight_rgb) * out.sky_scale;
  out.perez_Y = {sky.Y.A, sky.Y.B, sky.Y.C, sky.Y.D, sky.Y.E};
  out.perez_x = {sky.x.A, sky.x.B, sky.x.C, sky.x.D, sky.x.E};
  out.perez_y = {sky.y.A, sky.y.B, sky.y.C, sky.y.D, sky.y.E};
  out.zenith_xyY = Eigen::Vector3d(sky.xz / sky.x.F(1.0, sky.theta_s), sky.yz / sky.y.F(1.0, sky.theta_s),
                                   sky.Yz / sky.Y.F(1.0, sky.theta_s));
  out.zenith_rgb = SkyRadiance(out, Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d away(-out.sun_dir.x(), -out.sun_dir.y(), 0.0);
  const Eigen::Vector3d side = away.norm() > 1e-6 ? Eigen::Vector3d(away.normalized() * std::cos(4 * kDeg) + Eigen::Vector3d(0, 0, std::sin(4 * kDeg)))
                                                   : Eigen::Vector3d(std::cos(4 * kDeg), 0, std::sin(4 * kDeg));
  out.horizon_rgb = SkyRadiance(out, side);
  out.sky_intensity = Luminance(out.ambient_rgb) / Luminance(kAmbientBase);
  // The sun: air mass, reddening, clouds, relative to the reference's 50 degrees.
  if (el > -1.0) {
    const double am = AirMass(el), am_ref = AirMass(50.0);
    const Eigen::Vector3d tau = Eigen::Vector3d(0.04, 0.08, 0.16) * (T / 3.0);
    const Eigen::Vector3d redden((-tau.x() * (am - am_ref)), (-tau.y() * (am - am_ref)), (-tau.z() * (am - am_ref)));
    const double above_clouds = DirectNormal(am) / DirectNormal(am_ref);
    const double direct = above_clouds * (1.0 - 0.95 * c);
    const Eigen::Vector3d colour = kSunBase.cwiseProduct(redden.array().exp().matrix());
    out.sun_rgb = colour * direct * fade;
    out.sun_intensity = direct * fade;
    out.sun_above_clouds_rgb = colour * above_clouds * fade;
  }
  out.cloud_threshold = CloudThreshold(c);
  // Where the pattern starts: anywhere in a 1000 km square, by the seed.
  out.cloud_offset_km = Eigen::Vector2d(CloudHash(static_cast<std::int64_t>(seed), 1), CloudHash(static_cast<std::int64_t>(seed), 2)) * 1000.0;
  return out;
}

Eigen::Vector3d SkyRadiance(const SkyLight& sky, const Eigen::Vector3d& d) {
  if (!sky.preetham) {
    const double up = std::clamp(d.z(), 0.0, 1.0);
    return sky.horizon_rgb + (sky.zenith_rgb - sky.horizon_rgb) * std::pow(up, 0.6);
  }
  const Perez Y{sky.perez_Y[0], sky.perez_Y[1], sky.perez_Y[2], sky.perez_Y[3], sky.perez_Y[4]};
  const Perez x{sky.perez_x[0], sky.perez_x[1], sky.perez_x[2], sky.perez_x[3], sky.perez_x[4]};
  const Perez y{sky.perez_y[0], sky.perez_y[1], sky.perez_y[2], sky.perez_y[3], sky.perez_y[4]};
  Eigen::Vector3d s = sky.sun_dir;
  if (s.z() < 0.02) s = Eigen::Vector3d(s.x(), s.y(), 0.0).normalized() * std::sqrt(1 - 0.02 * 0.02) + Eigen::Vector3d(0, 0, 0.02);
  const double cos_theta = std::max(d.z(), 0.0);
  const double gamma = std::acos(std::clamp(d.dot(s), -1.0, 1.0));
  const Eigen::Vector3d rgb =
      XyYToRgb(sky.zenith_xyY.x() * x.F(cos_theta, gamma), sky.zenith_xyY.y() * y.F(cos_theta, gamma),
               sky.zenith_xyY.z() * Y.F(cos_theta, gamma));
  const Eigen::Vector3d grey = Eigen::Vector3d::Constant(Luminance(rgb));
  return ((1 - sky.cloud) * rgb + sky.cloud * grey).cwiseProduct(sky.twilight_rgb) * sky.sky_scale;
}

SkySample SkySeen(const SkyLight& sky, const Eigen::Vector3d& d) {
  SkySample out;
  const Eigen::Vector3d clear = SkyRadiance(sky, d);
  // The glow around the sun (smooth; its disc is drawn per pixel).
  const double cos_sun = std::max(d.dot(sky.sun_dir), 0.0);
  const Eigen::Vector3d glow = sky.sun_rgb * 0.25 * std::pow(cos_sun, 8.0);
  out.rgb = clear + glow;
  if (!sky.preetham || sky.cloud <= 0 || d.z() <= 0) return out;
  const double c = sky.cloud;
  // The deck's point along d, and the footprint there of the cube map's
  // texel (stretched by 1 / sin(elevation) along the ray).
  const double up = std::max(d.z(), 1e-3);
  const double range_km = kDeckKm / up;
  const Eigen::Vector2d at = d.head<2>() * range_km + sky.cloud_offset_km;
  const double footprint = range_km * kTexelRad / up / kBroadestKm;
  const double n = DeckNoise(at / kBroadestKm, footprint);
  // Optical depth: soft edges, cores the thicker the more of the sky is covered.
  const double density = std::clamp((n - sky.cloud_threshold) / kEdge, 0.0, 1.0);
  const double tau_near = (6.0 + 14.0 * c) * std::pow(density, 1.5);
  // A cloud lit by the sun above it: thin parts white, thick cores grey,
  // thin parts near the sun brighter still (forward scattering: the
  // silver lining); the sky's light on it besides. As the cover closes the
  // deck becomes the model's overcast, the grey sky the light assumes.
  auto lit = [&](double tau) -> Eigen::Vector3d {
    const double body = 0.45 + 0.35 * std::exp(-0.2 * tau);
    const double forward = 1.2 * std::pow(cos_sun, 16.0) * std::exp(-0.35 * tau);
    const Eigen::Vector3d sunlit = sky.sun_above_clouds_rgb * (body + forward) + 0.6 * sky.ambient_rgb;
    return sunlit + (clear - sunlit) * std::clamp((c - 0.6) / 0.4, 0.0, 1.0);
  };
  const double t_near = std::exp(-tau_near);
  const Eigen::Vector3d near = out.rgb * t_near + lit(tau_near) * (1 - t_near);
  // Far off (where the texels cover the broadest clouds) the deck is seen
  // as its mean: the share c of it cloud of middling depth.
  const double far_weight = std::clamp(footprint - 0.5, 0.0, 1.0);
  const double tau_mean = 0.5 * (6.0 + 14.0 * c);
  const double t_mean = 1 - c * (1 - std::exp(-tau_mean));
  const Eigen::Vector3d far = out.rgb * t_mean + lit(tau_mean) * (1 - t_mean);
  out.rgb = near + (far - near) * far_weight;
  out.transmittance = t_near + (t_mean - t_near) * far_weight;
  return out;
}

}  // namespace trail::render
