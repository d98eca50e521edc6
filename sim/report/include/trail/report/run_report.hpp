#pragma once
/// What a person looks at after a run: report.html with the overhead map
/// (trail, trajectory coloured by segment, failure and restart points),
/// the distance over time, a per-section accuracy table, the segments,
/// sample frames with overlays and the camera video with overlays.

#include <opencv2/core.hpp>
#include <memory>
#include <string>
#include <vector>

#include "trail/report/run_result.hpp"
#include "trail/report/world_map.hpp"
#include "trail/specs/scenario.hpp"
#include "trail/worlds/world.hpp"

namespace trail::report {

/// The camera's frames with their overlays, as an MP4 (H.264 where the
/// OpenCV build's FFmpeg has it, else MPEG-4 part 2). Opens on the first
/// frame; every frame must have that frame's size.
class OverlayVideo {
 public:
  OverlayVideo(std::string path, double fps);
  ~OverlayVideo();
  OverlayVideo(const OverlayVideo&) = delete;
  OverlayVideo& operator=(const OverlayVideo&) = delete;
  void Add(const cv::Mat& bgr);
  /// Finishes the file; returns its codec ("h264", "mpeg4") or "" when
  /// nothing could be written (no frames, or no encoder).
  std::string Close();

 private:
  struct Writer;
  std::string path_;
  double fps_;
  std::unique_ptr<Writer> writer_;
  std::string codec_;
};

/// Per section type of the trail: frames, distance, median overlap and
/// median absolute errors (lateral offset and heading against the trail
/// for the robot; with the arc tracker, its state's dx, theta and w).
struct SectionAccuracy {
  std::string section;
  int frames{0};
  double median_overlap{0};
  double median_abs_lateral_m{0}, median_abs_heading_deg{0};
  bool arc{false};
  double median_dx_error_m{0}, median_theta_error_deg{0}, median_w_error_m{0};
};
std::vector<SectionAccuracy> AccuracyBySection(const worlds::World& world, const RunResult& result);

/// Writes map.png, distance.png / .svg and report.html into `out_dir`
/// (video.mp4 and overlays/ are the bed's); `video_codec` as
/// OverlayVideo::Close gave it ("" for no video); the map's trail field when
/// the caller has it (DrawWorldMap).
void WriteRunReport(const worlds::World& world, const specs::Scenario& scenario, const RunResult& result,
                    const std::string& out_dir, const std::string& video_codec, const MapFields* fields = nullptr);

}  // namespace trail::report
