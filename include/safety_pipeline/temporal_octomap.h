// Temporal OctoMap core: an occupancy octree whose nodes carry the time they were last observed,
// a ground footprint of what the camera saw, and an incrementally updated 2-D projection.
// No ROS in here: times are seconds (message stamps), poses are octomath::Pose6D in the map frame.
#ifndef SAFETY_PIPELINE_TEMPORAL_OCTOMAP_H
#define SAFETY_PIPELINE_TEMPORAL_OCTOMAP_H

#include <octomap/OcTreeNode.h>
#include <octomap/OccupancyOcTreeBase.h>
#include <octomap/math/Pose6D.h>

#include <cstdint>
#include <functional>
#include <queue>
#include <string>
#include <utility>
#include <vector>

namespace safety_pipeline {

// An occupancy node stamped with the message time (seconds) of its last observation and the time
// it expires. On an inner node the deadline is a lower bound of the deadlines below it, so expiry
// only walks the subtrees where something expires.
class StampedNode : public octomap::OcTreeNode {
 public:
  StampedNode() = default;
  StampedNode(const StampedNode&) = default;
  // octomap 1.9.7's deleteNode(key) deletes an inner node whose last child it removed without
  // freeing its (now empty) child array, which the base destructor asserts against: free it here.
  ~StampedNode() {
    delete[] children;
    children = nullptr;
  }
  bool operator==(const StampedNode& rhs) const {
    return value == rhs.value && stamp == rhs.stamp && deadline == rhs.deadline;
  }
  void copyData(const StampedNode& from) {
    octomap::OcTreeNode::copyData(from);
    stamp = from.stamp;
    deadline = from.deadline;
  }
  double stamp = 0.0;     // last observation (leaves)
  double deadline = 0.0;  // expiry time (leaves); a lower bound of the leaves' below (inner nodes)
};

class StampedOcTree : public octomap::OccupancyOcTreeBase<StampedNode> {
 public:
  explicit StampedOcTree(double resolution) : octomap::OccupancyOcTreeBase<StampedNode>(resolution) {}
  StampedOcTree* create() const override { return new StampedOcTree(resolution); }
  std::string getTreeType() const override { return "StampedOcTree"; }
};

// Tunables; the names in comments are the node's private parameters, used in error messages.
struct TemporalOctomapConfig {
  double resolution = 0.5;           // resolution: voxel edge (m)
  double prob_hit = 0.7;             // sensor_model/hit
  double prob_miss = 0.4;            // sensor_model/miss
  double clamp_min = 0.12;           // sensor_model/min
  double clamp_max = 0.97;           // sensor_model/max
  double occupancy_threshold = 0.5;  // occupancy_threshold
  double max_range = 30.0;           // sensor_model/max_range: points and ground farther from the sensor are
                                     //   ignored (m)
  double lifetime = 5.0;             // lifetime: a node in the camera's view not re-observed within it is removed (s)
  double memory = 5.0;               // memory: a node out of view is kept this long after its last observation
  double memory_confirmation = 0.9;  // memory_confirmation: occupancy probability an occupied node must reach
                                     //   to be kept by memory (3 scans at hit 0.7; at most clamp_max); below it, it
                                     //   expires after lifetime wherever it is: a one-frame false detection is not
                                     //   remembered
                                     //   (s, >= lifetime; 0: the whole flight; = lifetime: expiry ignores the view)
  double ground_z = 0.0;             // ground_z: height of the ground plane (m)
  double footprint_height = 1.8;     // footprint_height: a ground cell is observed when the column up to this
                                     //   height above it projects into the image (m, >= 0): a standing person there
                                     //   is in view whole, so the detector could see them
  double min_z = -1.0;               // occupancy_min_z, occupancy_max_z: occupied voxels in this height band
  double max_z = 3.0;                //   project to the grid as 100 (m)
};

// Throws std::invalid_argument "parameter ~NAME = VALUE is out of range: must be EXPECTATION"
// for the first out-of-range field of config.
void validate(const TemporalOctomapConfig& config);
// The same message format for any other parameter (used by the node for its own ones).
void checkParameter(bool ok, const std::string& name, double value, const std::string& expectation);

// Why a cloud stamped `stamp` (s) is refused at `now` (s, the same clock): more than `max_lead`
// ahead of now (~max_stamp_lead) or more than `max_age` behind it (~max_stamp_age). Empty when
// the stamp is acceptable. Such stamps wiped the map (a clock that seems to jump) or crashed tf.
std::string stampProblem(double stamp, double now, double max_lead, double max_age);

// A cloud whose points all land more than this far (m) outside [min_z, max_z] in the map is
// refused: its frame is not the one its points were computed in (a body frame for optical points).
constexpr double kBandSlack = 3.0;

// Pinhole intrinsics of a rectified image (sensor_msgs/CameraInfo K, width, height).
struct CameraModel {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  unsigned width = 0, height = 0;
};

// The convention of the frame a camera's images (and camera_info) are stamped in: optical
// (REP 103: z forward, x right, y down) or body (a camera link: x forward, y left, z up).
enum class CameraConvention { kOptical, kBody };

// "optical" or "body"; throws std::invalid_argument naming ~camera_convention otherwise.
CameraConvention cameraConvention(const std::string& name);

// The pose of the camera's optical frame, given the pose of its frame of `convention` (the
// two share their origin).
octomath::Pose6D opticalPose(const octomath::Pose6D& frame_in_map, CameraConvention convention);

struct ScanStats {
  unsigned used = 0;          // finite points within max_range, inserted
  unsigned invalid = 0;       // NaN / inf
  unsigned out_of_range = 0;  // beyond max_range (not inserted, no free ray either)
};

// The projection: row-major (row = y, column = x) like nav_msgs/OccupancyGrid.data; cell (0, 0)
// has its corner at (origin_x, origin_y). 100 occupied, 0 observed free within the lifetime,
// 1 remembered free (observed free, but not within the lifetime: only with ~memory > ~lifetime),
// -1 unknown.
struct ProjectedMap {
  static constexpr int8_t kOccupied = 100, kFree = 0, kRemembered = 1, kUnknown = -1;
  double resolution = 0, origin_x = 0, origin_y = 0;
  unsigned width = 0, height = 0;
  std::vector<int8_t> cells;
  int8_t at(double x, double y) const;  // kUnknown outside the grid
};

// One occupied voxel for the lifetime view: centre, edge, remaining lifetime in [0, 1] (1 just
// observed, 0 about to expire) and whether it is remembered (out of view, not observed within
// the lifetime, kept by ~memory).
struct OccupiedVoxel {
  double x, y, z, size, remaining;
  bool remembered;
};

class TemporalOctomap {
 public:
  explicit TemporalOctomap(const TemporalOctomapConfig& config);  // throws std::invalid_argument

  // Ground cells (keys at ground_z) whose centres the camera sees: in front of it, inside the
  // image with the point footprint_height above them, within max_range of the camera.
  // camera_in_map is the optical frame (z forward).
  octomap::KeySet footprint(const CameraModel& camera, const octomath::Pose6D& camera_in_map) const;

  // Inserts a scan: points in the sensor frame (sensor_in_map puts them in the map), ray cast
  // from the sensor origin to each end voxel (free), end voxels occupied; `observed_ground`
  // (from footprint()) is marked free too, except voxels occupied in this scan. Every touched
  // node is stamped with `stamp` and kept until `stamp + memory` (an occupied one below
  // memory_confirmation until `stamp + lifetime`); a node of the height band in
  // the columns of `observed_ground` that this scan did not touch was in view and not seen
  // again, so it expires `lifetime` after its last observation. The rays' air (free nodes on the
  // rays that are not observed ground) expires after `lifetime` whatever the view.
  ScanStats insert(const std::vector<octomap::point3d>& points, const octomath::Pose6D& sensor_in_map,
                   double stamp, const octomap::KeySet& observed_ground = octomap::KeySet());

  // Removes every node whose deadline is before now (collect, then delete); returns the number
  // removed. Free columns observed last before now - lifetime turn remembered in the next
  // projection. A clock that jumped back by more than a lifetime (a restarted bag) clears all.
  unsigned expire(double now);

  // Brings the projection up to date, recomputing only the columns changed since the last call.
  const ProjectedMap& project();

  // Why the points (sensor frame) do not belong in this map (empty when they do): they hold
  // finite points within max_range and every one lands more than kBandSlack outside
  // [min_z, max_z] once put in the map by sensor_in_map. Such a cloud is not to be inserted.
  std::string bandProblem(const std::vector<octomap::point3d>& points, const octomath::Pose6D& sensor_in_map) const;

  std::vector<OccupiedVoxel> occupiedVoxels(double now) const;
  unsigned leafCount() const { return leaves_; }
  // Stamp of the newest scan inserted (0 before the first).
  double newestStamp() const { return newest_stamp_; }
  const StampedOcTree& tree() const { return tree_; }
  const TemporalOctomapConfig& config() const { return config_; }

 private:
  // lasting: kept by memory in the height band (false: one lifetime, the rays' air)
  void observe(const octomap::OcTreeKey& key, bool occupied, double stamp, bool lasting = true);
  // Lowers the deadline of the band's nodes in the view's columns that `stamp` did not touch.
  void forgetUnconfirmed(const octomap::KeySet& observed_ground, double stamp);
  double collectExpired(StampedNode* node, const octomap::OcTreeKey& key, unsigned depth, double now,
                        std::vector<octomap::OcTreeKey>& expired);
  void markDirty(const octomap::OcTreeKey& key);
  int8_t columnValue(octomap::key_type kx, octomap::key_type ky, double* newest) const;
  void growGrid(octomap::key_type min_kx, octomap::key_type min_ky, octomap::key_type max_kx,
                octomap::key_type max_ky);

  TemporalOctomapConfig config_;
  StampedOcTree tree_;
  unsigned leaves_ = 0;
  double newest_stamp_ = 0.0;
  octomap::key_type ground_kz_, band_min_kz_, band_max_kz_, scan_min_kz_;
  float confirmed_log_odds_;  // memory_confirmation (at most sensor_model/max) as log-odds
  std::vector<uint32_t> dirty_;  // columns (kx << 16 | ky) changed since the last projection
  double now_ = 0.0;             // the clock of the latest expire()
  // Free columns by the time they stop being fresh (newest stamp + lifetime), earliest on top;
  // only when ~memory > ~lifetime. An entry of a column observed again since is popped harmlessly.
  std::priority_queue<std::pair<double, uint32_t>, std::vector<std::pair<double, uint32_t>>, std::greater<>> fresh_until_;
  ProjectedMap map_;
  octomap::key_type map_kx0_ = 0, map_ky0_ = 0;  // key of cell (0, 0)
};

}  // namespace safety_pipeline

#endif  // SAFETY_PIPELINE_TEMPORAL_OCTOMAP_H
