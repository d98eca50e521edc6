#include "synthetic.hpp"

#include <opencv2/imgproc.hpp>

namespace trail::tracker::testing {

cv::Mat Blobs(cv::Size size, double scale, std::uint64_t seed) {
  cv::RNG rng(seed);  // a local, seeded OpenCV generator: deterministic
  const cv::Size coarse(std::max(2, static_cast<int>(size.width / scale)),
                        std::max(2, static_cast<int>(size.height / scale)));
  cv::Mat small(coarse, CV_32F);
  rng.fill(small, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::Mat out;
  cv::resize(small, out, size, 0, 0, cv::INTER_CUBIC);
  return cv::min(cv::max(out, 0.0), 1.0);
}

cv::Mat TriangleImage(cv::Size size, const Triangle& trail, cv::Scalar tread, cv::Scalar border,
                      double noise, std::uint64_t seed) {
  cv::Mat img(size, CV_8UC3, border);
  img.setTo(tread, TriangleMask(trail, size));
  cv::Mat n(size, CV_16SC3);
  cv::RNG rng(seed);
  rng.fill(n, cv::RNG::NORMAL, 0.0, noise);
  cv::Mat out;
  cv::add(img, n, out, cv::noArray(), CV_8UC3);
  return out;
}

}  // namespace trail::tracker::testing
