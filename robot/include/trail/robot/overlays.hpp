#pragma once
/// What a person looks at to judge a tracker's frame: its estimate drawn
/// over the picture it worked on, beside the truth when there is one.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "trail/tracker/arc_tracker.hpp"
#include "trail/tracker/fisheye_model.hpp"
#include "trail/tracker/kinect_tracker.hpp"
#include "trail/tracker/triangle_tracker.hpp"

namespace trail::robot {

/// Draws the estimated triangle (red LAB, green AB, blue L) and the true
/// trail's outline (yellow) on a copy of `bgr`.
cv::Mat DrawOverlay(const cv::Mat& bgr, const cv::Mat& trail_mask,
                    const tracker::TriangleEstimate& estimate, const std::string& caption);

/// Draws the arc tracker's estimated region (its cue's colour) and the true
/// state's region (yellow) over [d_min, d_max], through the calibrated
/// fisheye, on a copy of `bgr`.
cv::Mat DrawArcOverlay(const cv::Mat& bgr, const tracker::FisheyeModel& camera, const tracker::TrailState& truth,
                       const tracker::ArcEstimate& estimate, double d_min, double d_max, const std::string& caption);

/// The Kinect paper's view of one frame: the Kinects' pictures side by side with the
/// estimated (red; thick when reported as trail) and true (yellow) regions
/// over [d_min, d_max] projected through their calibrations, and under them
/// the tracker's three vehicle-coordinate maps (mode label, height MAD,
/// normal MAD of `maps`, the tracker's of that frame; x forward up the
/// page) with the same two outlines.
cv::Mat DrawKinectOverlay(const std::vector<cv::Mat>& pictures, const tracker::KinectTracker& tracker,
                          const tracker::KinectMaps& maps, const tracker::TrailState& truth,
                          const tracker::KinectEstimate& estimate, const std::string& caption);

}  // namespace trail::robot
