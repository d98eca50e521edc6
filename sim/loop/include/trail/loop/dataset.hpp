#pragma once
/// Labelled data sets (`trailbed dataset`): the forward camera's pictures
/// at places along the trails of many worlds, each world drawn with its own
/// scenario keys (the sweep's random design), written in the Freiburg
/// Forest layout (rgb/, masks/ with the trail at RGB 170,170,170) with the
/// camera's depth, its calibration, the scenario that made each world, and
/// an index of every frame's truth (pose, the trail's state, the keys).
/// A world is the unit of work: written whole, then recorded
/// (parts/<world>.json), so that a killed run resumes where it stopped and
/// shards (`--shard K/N`, every N-th world) merge into one set.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace trail::loop {

struct DatasetOptions {
  /// Scenario files; world i is made from file i mod (number of files).
  std::vector<std::string> scenarios;
  /// The output folder (claimed as the `dataset` command's; resumable).
  std::string out_dir;
  /// Frames in the whole set (all shards). In [1, 10000000].
  long frames{0};
  /// Frames along each world's trail (the last world may have fewer). In [1, 10000].
  int frames_per_world{100};
  /// A YAML file of the keys each world draws: `vary:` a list in the
  /// sweep's syntax ({key, range: [lo, hi]} or {key, values: [...]}), and
  /// optionally `overrides:` (keys set in every world). "" for none: the
  /// worlds differ only in their seeds.
  std::string vary_file;
  /// `--size WxH`: the camera's picture size (camera.width, camera.height;
  /// its field of view stays); 0 x 0 keeps each scenario's.
  int width{0}, height{0};
  /// The stream everything random comes from: the draws, the worlds'
  /// seeds (so the set's worlds are not the suite's), the places.
  std::uint64_t seed{1};
  /// The camera up to this far left or right of the centreline (m). In [0, 5].
  double max_lateral_m{0.5};
  /// The robot's heading up to this far off the trail's (deg). In [0, 60].
  double max_heading_deg{10};
  /// Frames the camera's exposure and white balance settle over at a
  /// world's first place; after that one frame a place, the controller
  /// carried along as when driving. In [1, 200].
  int settle_frames{20};
  /// "jpg" (quality `jpeg_quality`, as the Freiburg photographs) or "png".
  std::string image_format{"jpg"};
  int jpeg_quality{95};
  /// This process's share: the worlds whose index is shard_index modulo
  /// shard_count.
  int shard_index{0}, shard_count{1};
  /// Make again the worlds an earlier run finished (default: keep them).
  bool rerun{false};
  /// Worlds made at the same time, each in a process of its own; 0: one
  /// per core. The files do not depend on it. A process that already runs
  /// threads (one that has rendered before) makes them itself.
  int jobs{0};
};

/// Where a data set stands, for a progress line.
struct DatasetProgress {
  long frames_done{0}, frames_total{0};
  int worlds_done{0}, worlds_total{0}, worlds_kept{0};
  double elapsed_s{0};
  double eta_s{-1};
};

struct DatasetSummary {
  int worlds{0};         ///< this shard's worlds
  int worlds_kept{0};    ///< of which an earlier run had finished
  long frames{0};        ///< this shard's frames (kept ones included)
  long frames_made{0};   ///< frames rendered by this run
  double wall_s{0};      ///< this run's wall time
  int processes{1};      ///< processes that made the worlds
};

/// Writes the data set (see the file comment). Every input is checked
/// before anything is written: bad options, a vary file's keys or a
/// scenario are common::InputError naming the file, the key and what is
/// allowed.
DatasetSummary WriteDataset(const DatasetOptions& options,
                            const std::function<void(const DatasetProgress&)>& progress = {});

/// True when `dir` is a data set's folder (its manifest names `dataset`).
bool IsDatasetFolder(const std::string& dir);

/// Combines the folders of a data set's shards into `out_dir`: the same
/// plan (options and inputs) in each, no world twice; files hard-linked
/// where the file system allows, else copied; then the index. Returns the
/// merged set's worlds and frames.
DatasetSummary MergeDatasets(const std::vector<std::string>& shard_dirs, const std::string& out_dir);

/// The mask colours (RGB) of the Freiburg Forest layout the bed writes.
struct MaskClass {
  const char* name;
  unsigned char r, g, b;
  const char* what;
};
const std::vector<MaskClass>& DatasetMaskClasses();

}  // namespace trail::loop
