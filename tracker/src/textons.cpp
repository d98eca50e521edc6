#include "trail/tracker/textons.hpp"

#include <algorithm>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "trail/common/random.hpp"
#include "trail/common/validation.hpp"

namespace trail::tracker {
namespace {

int Dims(Cue cue) { return cue == Cue::kLab ? 3 : cue == Cue::kAb ? 2 : 1; }

// Copies the valid pixels' features for `cue` into an N x dims matrix.
cv::Mat Features(const LabImage& image, Cue cue, std::vector<int>& index) {
  const int dims = Dims(cue);
  index.clear();
  const int n = image.lab.rows * image.lab.cols;
  index.reserve(static_cast<size_t>(n));
  const auto* sat = image.saturation.ptr<uchar>();
  for (int i = 0; i < n; ++i)
    if (sat[i] == 0) index.push_back(i);
  cv::Mat data(static_cast<int>(index.size()), dims, CV_32F);
  const auto* lab = image.lab.ptr<cv::Vec3f>();
  for (int r = 0; r < data.rows; ++r) {
    const cv::Vec3f& p = lab[index[r]];
    float* out = data.ptr<float>(r);
    if (cue == Cue::kLab) {
      out[0] = p[0], out[1] = p[1], out[2] = p[2];
    } else if (cue == Cue::kAb) {
      out[0] = p[1], out[1] = p[2];
    } else {
      out[0] = p[0];
    }
  }
  return data;
}

float Distance2(const float* a, const float* b, int dims) {
  float d = 0;
  for (int k = 0; k < dims; ++k) d += (a[k] - b[k]) * (a[k] - b[k]);
  return d;
}

// Nearest centre for every sample.
void Assign(const cv::Mat& data, const cv::Mat& centres, cv::Mat& labels) {
  labels.create(data.rows, 1, CV_32S);
  for (int r = 0; r < data.rows; ++r) {
    float best = std::numeric_limits<float>::max();
    int best_k = 0;
    for (int k = 0; k < centres.rows; ++k) {
      const float d = Distance2(data.ptr<float>(r), centres.ptr<float>(k), data.cols);
      if (d < best) best = d, best_k = k;
    }
    labels.at<int>(r) = best_k;
  }
}

// k-means++ seeding (Arthur & Vassilvitskii 2007) from our own stream.
cv::Mat SeedCentres(const cv::Mat& data, int k, common::Rng& rng) {
  cv::Mat centres(k, data.cols, CV_32F);
  std::vector<double> d2(static_cast<size_t>(data.rows), std::numeric_limits<double>::max());
  int pick = static_cast<int>(rng.Uniform() * data.rows);
  for (int c = 0; c < k; ++c) {
    data.row(pick).copyTo(centres.row(c));
    double total = 0;
    for (int r = 0; r < data.rows; ++r) {
      d2[r] = std::min(d2[r], static_cast<double>(Distance2(data.ptr<float>(r),
                                                            centres.ptr<float>(c), data.cols)));
      total += d2[r];
    }
    if (total <= 0) {  // fewer distinct colours than clusters
      pick = static_cast<int>(rng.Uniform() * data.rows);
      continue;
    }
    double u = rng.Uniform() * total;
    pick = data.rows - 1;
    for (int r = 0; r < data.rows; ++r) {
      u -= d2[r];
      if (u < 0) {
        pick = r;
        break;
      }
    }
  }
  return centres;
}

}  // namespace

std::string_view CueName(Cue cue) {
  switch (cue) {
    case Cue::kLab: return "LAB";
    case Cue::kAb: return "AB";
    case Cue::kL: return "L";
  }
  return "?";
}

void TextonOptions::Validate() const {
  auto fail = [](const std::string& key, double v, const std::string& rule) {
    throw common::ValidationError(key, common::ValueText(v), "must be " + rule);
  };
  if (k < 2 || k > 32) fail("k", k, "in [2, 32]");
  if (over_saturated < 1 || over_saturated > 255) fail("over_saturated", over_saturated, "in [1, 255]");
  if (under_saturated < 0 || under_saturated >= over_saturated)
    fail("under_saturated", under_saturated, "in [0, over_saturated)");
  if (max_iterations < 1) fail("max_iterations", max_iterations, ">= 1");
  if (!(epsilon > 0)) fail("epsilon", epsilon, "> 0");
}

LabImage ToLab(const cv::Mat& bgr, const TextonOptions& options) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("ToLab: expects an 8-bit BGR image");
  LabImage out;
  cv::Mat f;
  bgr.convertTo(f, CV_32FC3, 1.0 / 255.0);
  cv::cvtColor(f, out.lab, cv::COLOR_BGR2Lab);
  out.saturation.create(bgr.size(), CV_8UC1);
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* px = bgr.ptr<cv::Vec3b>(y);
    auto* s = out.saturation.ptr<uchar>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const int hi = std::max({px[x][0], px[x][1], px[x][2]});
      s[x] = hi >= options.over_saturated ? 2 : hi <= options.under_saturated ? 1 : 0;
    }
  }
  return out;
}

Textonizer::Textonizer(TextonOptions options) : options_(options) { options_.Validate(); }

void Textonizer::Reset() {
  for (auto& c : centres_) c.release();
}

cv::Mat Textonizer::Label(const LabImage& image, Cue cue) {
  const int k = options_.k;
  cv::Mat labels(image.lab.size(), CV_8UC1);
  // Saturated pixels get their own two labels and take no part in k-means.
  const auto* sat = image.saturation.ptr<uchar>();
  auto* out = labels.ptr<uchar>();
  const int n = image.lab.rows * image.lab.cols;
  for (int i = 0; i < n; ++i) out[i] = sat[i] == 1 ? uchar(k) : sat[i] == 2 ? uchar(k + 1) : 0;

  std::vector<int> index;
  cv::Mat data = Features(image, cue, index);
  if (data.rows < k) return labels;  // too few valid pixels to cluster

  cv::Mat& centres = centres_[static_cast<int>(cue)];
  if (centres.empty()) {
    common::Rng rng(0x7e47011u + static_cast<unsigned>(cue));
    centres = SeedCentres(data, k, rng);
  }
  cv::Mat assignment;
  Assign(data, centres, assignment);
  // OpenCV's k-means from our initial labels: no use of its global RNG.
  cv::Mat new_centres;
  cv::kmeans(data, k, assignment,
             cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                              options_.max_iterations, options_.epsilon),
             1, cv::KMEANS_USE_INITIAL_LABELS, new_centres);
  centres = new_centres;
  for (int r = 0; r < data.rows; ++r) out[index[r]] = static_cast<uchar>(assignment.at<int>(r));
  return labels;
}

}  // namespace trail::tracker
