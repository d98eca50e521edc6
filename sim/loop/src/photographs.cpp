#include "images.hpp"
#include "trail/loop/photographs.hpp"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "trail/common/json_text.hpp"
#include "trail/common/output.hpp"
#include "trail/common/statistics.hpp"
#include "trail/common/validation.hpp"
#include "trail/robot/overlays.hpp"

namespace trail::loop {
namespace fs = std::filesystem;

namespace {

PhotoEstimate EstimateOf(const std::string& file, const tracker::TriangleEstimate& e) {
  PhotoEstimate p;
  p.file = file;
  const auto v = e.triangle.Vertices(e.image_size.height);
  for (int i = 0; i < 3; ++i) p.triangle[static_cast<size_t>(i)] = {v[static_cast<size_t>(i)].x, v[static_cast<size_t>(i)].y};
  p.cue = std::string(tracker::CueName(e.cue));
  p.likelihood = e.likelihood;
  p.trail = e.trail;
  return p;
}

tracker::TriangleTracker MakeTracker(const PhotoOptions& options) {
  tracker::TriangleTrackerOptions o;
  o.single_image_iterations = options.iterations;
  o.seed = options.seed;
  return tracker::TriangleTracker(o);
}

nlohmann::json ToJson(const PhotoEstimate& p, bool with_overlap) {
  nlohmann::json j = {{"file", p.file},
                      {"triangle", {{p.triangle[0][0], p.triangle[0][1]},
                                    {p.triangle[1][0], p.triangle[1][1]},
                                    {p.triangle[2][0], p.triangle[2][1]}}},
                      {"cue", p.cue},
                      {"likelihood", p.likelihood},
                      {"trail", p.trail}};
  if (with_overlap) j["overlap"] = p.overlap ? nlohmann::json(*p.overlap) : nlohmann::json();
  return j;
}

}  // namespace

cv::Mat ReadPhotograph(const std::string& path) { return ReadImageFile(path, cv::IMREAD_COLOR); }

std::vector<PhotoEstimate> FindTrail(const std::vector<std::string>& images, const PhotoOptions& options) {
  tracker::TriangleTracker tracker = MakeTracker(options);
  std::vector<PhotoEstimate> out;
  for (const std::string& path : images) out.push_back(EstimateOf(path, tracker.FindInImage(ReadPhotograph(path))));
  return out;
}

PhotoEvaluation EvaluatePhotographs(const std::string& image_dir, const std::string& mask_dir,
                                    const PhotoOptions& options) {
  if (!fs::is_directory(image_dir)) throw common::InputError(image_dir + ": --images is not a directory");
  if (!fs::is_directory(mask_dir)) throw common::InputError(mask_dir + ": --masks is not a directory");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(image_dir)) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".JPG" || ext == ".PNG") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw common::InputError(image_dir + ": no .jpg/.jpeg/.png images");
  tracker::TriangleTracker tracker = MakeTracker(options);
  if (!options.overlay_dir.empty()) fs::create_directories(options.overlay_dir);
  PhotoEvaluation r;
  std::vector<double> overlaps, baseline;
  for (const fs::path& file : files) {
    const fs::path mask_path = fs::path(mask_dir) / (file.stem().string() + ".png");
    const cv::Mat img = ReadPhotograph(file.string());
    const cv::Mat mask_bgr = ReadPhotograph(mask_path.string());
    if (mask_bgr.size() != img.size())
      throw common::InputError(mask_path.string() + ": mask size differs from its image " + file.string());
    cv::Mat mask;
    cv::inRange(mask_bgr, cv::Scalar(170, 170, 170), cv::Scalar(170, 170, 170), mask);
    const tracker::TriangleEstimate e = tracker.FindInImage(img);
    PhotoEstimate p = EstimateOf(file.filename().string(), e);
    p.mask_has_trail = cv::countNonZero(mask) > 0;
    if (p.mask_has_trail) {
      p.overlap = tracker::TriangleOverlap(e.triangle, mask);
      // The fixed centre-bottom triangle of the triangle tracker's paper, for scale.
      const tracker::Triangle fixed{0.5 * img.cols, 0.5 * img.rows, 0.25 * img.cols, 0.75 * img.cols};
      overlaps.push_back(*p.overlap);
      baseline.push_back(tracker::TriangleOverlap(fixed, mask));
      r.trail_reported += e.trail ? 1 : 0;
    } else {
      ++r.no_trail_images;
      r.no_trail_correct += e.trail ? 0 : 1;
    }
    common::ThrowIfInterrupted();
    if (!options.overlay_dir.empty()) {
      char caption[128];
      std::snprintf(caption, sizeof caption, "%s L=%.2f", p.cue.c_str(), e.likelihood);
      const fs::path overlay = fs::path(options.overlay_dir) / (file.stem().string() + ".png");
      if (!cv::imwrite(overlay.string(), robot::DrawOverlay(img, mask, e, caption)))
        throw std::runtime_error(overlay.string() + ": cannot write");
    }
    r.images.push_back(p);
  }
  r.trail_images = static_cast<int>(overlaps.size());
  r.median_overlap = common::Median(overlaps);
  r.median_overlap_fixed_triangle = common::Median(baseline);
  return r;
}

std::string PhotoJson(const std::vector<PhotoEstimate>& images) {
  nlohmann::json rows = nlohmann::json::array();
  for (const PhotoEstimate& p : images) rows.push_back(ToJson(p, false));
  return common::JsonText(nlohmann::json{{"images", rows}});
}

std::string PhotoJson(const PhotoEvaluation& e) {
  nlohmann::json rows = nlohmann::json::array();
  for (const PhotoEstimate& p : e.images) rows.push_back(ToJson(p, true));
  return common::JsonText(nlohmann::json{{"images", rows},
                        {"median_overlap", e.median_overlap},
                        {"median_overlap_fixed_triangle", e.median_overlap_fixed_triangle},
                        {"trail_images", e.trail_images},
                        {"no_trail_images", e.no_trail_images},
                        {"no_trail_correct", e.no_trail_correct}});
}

}  // namespace trail::loop
