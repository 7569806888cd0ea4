#include "safety_pipeline/temporal_octomap.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace safety_pipeline {

namespace {

using octomap::key_type;
using octomap::OcTreeKey;
using octomap::point3d;

constexpr key_type kCentreKey = 32768;  // key of the centre of octomap's 16-level tree
constexpr double kNever = std::numeric_limits<double>::infinity();
constexpr unsigned kMinGridMargin = 16;  // cells added beside the observed area when the grid grows

uint32_t columnId(const OcTreeKey& key) { return static_cast<uint32_t>(key[0]) << 16 | key[1]; }

bool isFinite(const point3d& point) {
  return std::isfinite(point.x()) && std::isfinite(point.y()) && std::isfinite(point.z());
}

}  // namespace

void checkParameter(bool ok, const std::string& name, double value, const std::string& expectation) {
  if (ok) return;
  std::ostringstream message;
  message << "parameter ~" << name << " = " << value << " is out of range: must be " << expectation;
  throw std::invalid_argument(message.str());
}

void validate(const TemporalOctomapConfig& c) {
  checkParameter(c.resolution > 0 && c.resolution <= 10, "resolution", c.resolution, "in (0, 10] m");
  checkParameter(c.prob_hit > 0.5 && c.prob_hit < 1, "sensor_model/hit", c.prob_hit, "in (0.5, 1)");
  checkParameter(c.prob_miss > 0 && c.prob_miss < 0.5, "sensor_model/miss", c.prob_miss, "in (0, 0.5)");
  checkParameter(c.clamp_min > 0 && c.clamp_min < 0.5, "sensor_model/min", c.clamp_min, "in (0, 0.5)");
  checkParameter(c.clamp_max > 0.5 && c.clamp_max < 1, "sensor_model/max", c.clamp_max, "in (0.5, 1)");
  checkParameter(c.occupancy_threshold > c.clamp_min && c.occupancy_threshold < c.clamp_max, "occupancy_threshold",
                 c.occupancy_threshold, "between ~sensor_model/min and ~sensor_model/max");
  checkParameter(c.max_range > 0 && std::isfinite(c.max_range), "sensor_model/max_range", c.max_range, "> 0 m");
  checkParameter(c.lifetime > 0 && std::isfinite(c.lifetime), "lifetime", c.lifetime, "> 0 s");
  checkParameter(c.memory == 0 || (c.memory >= c.lifetime && std::isfinite(c.memory)), "memory", c.memory,
                 "0 (the whole flight) or >= ~lifetime s");
  checkParameter(c.memory_confirmation >= c.occupancy_threshold && c.memory_confirmation < 1, "memory_confirmation",
                 c.memory_confirmation, "in [~occupancy_threshold, 1)");
  checkParameter(std::isfinite(c.ground_z), "ground_z", c.ground_z, "finite");
  checkParameter(std::isfinite(c.footprint_height) && c.footprint_height >= 0, "footprint_height",
                 c.footprint_height, "finite and >= 0 m");
  checkParameter(std::isfinite(c.min_z), "occupancy_min_z", c.min_z, "finite");
  checkParameter(std::isfinite(c.max_z) && c.max_z > c.min_z, "occupancy_max_z", c.max_z,
                 "finite and > ~occupancy_min_z");
}

std::string stampProblem(double stamp, double now, double max_lead, double max_age) {
  std::ostringstream message;
  message.setf(std::ios::fixed);
  message.precision(3);
  if (!std::isfinite(stamp)) {
    message << "header.stamp " << stamp << " s is not finite";
  } else if (stamp > now + max_lead) {
    message << "header.stamp " << stamp << " s is " << stamp - now << " s ahead of now (" << now
            << " s), more than ~max_stamp_lead = " << max_lead
            << " s: check the sender's clock (with use_sim_time, that /clock runs)";
  } else if (stamp < now - max_age) {
    message << "header.stamp " << stamp << " s is " << now - stamp << " s behind now (" << now
            << " s), more than ~max_stamp_age = " << max_age
            << " s: a stamp of another clock? (replay a bag with use_sim_time true and rosbag play --clock)";
  }
  return message.str();
}

int8_t ProjectedMap::at(double x, double y) const {
  const double col = std::floor((x - origin_x) / resolution), row = std::floor((y - origin_y) / resolution);
  if (!(col >= 0 && row >= 0 && col < width && row < height)) return kUnknown;
  return cells[static_cast<size_t>(row) * width + static_cast<size_t>(col)];
}

TemporalOctomap::TemporalOctomap(const TemporalOctomapConfig& config)
    : config_((validate(config), config)), tree_(config.resolution) {
  tree_.setProbHit(config.prob_hit);
  tree_.setProbMiss(config.prob_miss);
  tree_.setClampingThresMin(config.clamp_min);
  tree_.setClampingThresMax(config.clamp_max);
  tree_.setOccupancyThres(config.occupancy_threshold);
  ground_kz_ = tree_.coordToKey(config.ground_z);
  band_min_kz_ = tree_.coordToKey(config.min_z);
  band_max_kz_ = tree_.coordToKey(config.max_z);
  scan_min_kz_ = std::min(ground_kz_, band_min_kz_);
  // the clamped log-odds are floats: a node at sensor_model/max counts as confirmed
  confirmed_log_odds_ = octomap::logodds(std::min(config.memory_confirmation, config.clamp_max)) - 1e-4f;
  map_.resolution = config.resolution;
}

CameraConvention cameraConvention(const std::string& name) {
  if (name == "optical") return CameraConvention::kOptical;
  if (name == "body") return CameraConvention::kBody;
  throw std::invalid_argument("parameter ~camera_convention = '" + name +
                              "' is out of range: must be one of optical, body (the convention of the frame of the "
                              "images and camera_info)");
}

octomath::Pose6D opticalPose(const octomath::Pose6D& frame_in_map, CameraConvention convention) {
  if (convention == CameraConvention::kOptical) return frame_in_map;
  // body x = optical z, body y = -optical x, body z = -optical y: roll -90 degrees, yaw -90 degrees
  static const octomath::Pose6D optical_in_body(octomath::Vector3(0, 0, 0), octomath::Quaternion(0.5, -0.5, 0.5, -0.5));
  return frame_in_map * optical_in_body;
}

octomap::KeySet TemporalOctomap::footprint(const CameraModel& camera, const octomath::Pose6D& camera_in_map) const {
  octomap::KeySet cells;
  const point3d centre = camera_in_map.trans();
  const double height = centre.z() - config_.ground_z;
  if (height <= 0 || height >= config_.max_range) return cells;
  // Candidates: the ground disk within max_range, narrowed to the image corners' ground
  // points when all four corners look below the horizon (the footprint is then their hull).
  const double radius = std::sqrt(config_.max_range * config_.max_range - height * height);
  double lo_x = centre.x() - radius, hi_x = centre.x() + radius;
  double lo_y = centre.y() - radius, hi_y = centre.y() + radius;
  double c_lo_x = kNever, c_hi_x = -kNever, c_lo_y = kNever, c_hi_y = -kNever;
  bool corners_on_ground = true;
  for (const double u : {0.0, static_cast<double>(camera.width)}) {
    for (const double v : {0.0, static_cast<double>(camera.height)}) {
      const point3d ray = camera_in_map.rot().rotate(point3d((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1));
      if (ray.z() >= 0) {
        corners_on_ground = false;
        continue;
      }
      const point3d hit = centre + ray * static_cast<float>(-height / ray.z());
      c_lo_x = std::min<double>(c_lo_x, hit.x());
      c_hi_x = std::max<double>(c_hi_x, hit.x());
      c_lo_y = std::min<double>(c_lo_y, hit.y());
      c_hi_y = std::max<double>(c_hi_y, hit.y());
    }
  }
  if (corners_on_ground) {
    lo_x = std::max(lo_x, c_lo_x);
    hi_x = std::min(hi_x, c_hi_x);
    lo_y = std::max(lo_y, c_lo_y);
    hi_y = std::min(hi_y, c_hi_y);
  }
  OcTreeKey lo, hi;
  if (lo_x > hi_x || lo_y > hi_y || !tree_.coordToKeyChecked(point3d(lo_x, lo_y, config_.ground_z), lo) ||
      !tree_.coordToKeyChecked(point3d(hi_x, hi_y, config_.ground_z), hi)) {
    return cells;
  }
  const octomath::Pose6D map_to_camera = camera_in_map.inv();
  const auto in_image = [&](const point3d& point) {
    const point3d in_camera = map_to_camera.transform(point);
    if (in_camera.z() <= 0) return false;
    const double u = camera.fx * in_camera.x() / in_camera.z() + camera.cx;
    const double v = camera.fy * in_camera.y() / in_camera.z() + camera.cy;
    return u >= 0 && u < camera.width && v >= 0 && v < camera.height;
  };
  const point3d up(0, 0, static_cast<float>(config_.footprint_height));
  for (unsigned kx = lo[0]; kx <= hi[0]; ++kx) {
    for (unsigned ky = lo[1]; ky <= hi[1]; ++ky) {
      const point3d cell(tree_.keyToCoord(kx), tree_.keyToCoord(ky), config_.ground_z);
      if ((cell - centre).norm() > config_.max_range) continue;
      // the column from the ground to footprint_height: a standing person there is in the image whole
      if (in_image(cell) && in_image(cell + up)) cells.insert(OcTreeKey(kx, ky, ground_kz_));
    }
  }
  return cells;
}

ScanStats TemporalOctomap::insert(const std::vector<point3d>& points, const octomath::Pose6D& sensor_in_map,
                                  double stamp, const octomap::KeySet& observed_ground) {
  ScanStats stats;
  octomap::KeySet occupied;
  for (const point3d& point : points) {
    OcTreeKey key;
    if (!isFinite(point)) {
      ++stats.invalid;
    } else if (point.norm() > config_.max_range || !tree_.coordToKeyChecked(sensor_in_map.transform(point), key)) {
      ++stats.out_of_range;
    } else {
      occupied.insert(key);
      ++stats.used;
    }
  }
  // Rays go to the centres of the distinct end voxels: the cost follows the occupied volume,
  // not the number of points, so a dense cloud of a few people stays cheap.
  octomap::KeySet air;
  octomap::KeyRay ray;
  for (const OcTreeKey& end : occupied) {
    if (tree_.computeRayKeys(sensor_in_map.trans(), tree_.keyToCoord(end), ray)) air.insert(ray.begin(), ray.end());
  }
  for (const OcTreeKey& key : observed_ground) {
    if (!occupied.count(key)) observe(key, false, stamp);
  }
  // The rays' air says nothing lasting about the ground below: it lives one lifetime.
  for (const OcTreeKey& key : air) {
    if (!occupied.count(key) && !observed_ground.count(key)) observe(key, false, stamp, false);
  }
  for (const OcTreeKey& key : occupied) observe(key, true, stamp);
  if (config_.memory != config_.lifetime) forgetUnconfirmed(observed_ground, stamp);
  newest_stamp_ = std::max(newest_stamp_, stamp);
  return stats;
}

void TemporalOctomap::forgetUnconfirmed(const octomap::KeySet& observed_ground, double stamp) {
  const unsigned depth = tree_.getTreeDepth();
  std::vector<StampedNode*> path(depth + 1);
  for (const OcTreeKey& ground : observed_ground) {
    for (unsigned kz = band_min_kz_; kz <= band_max_kz_; ++kz) {
      const OcTreeKey key(ground[0], ground[1], kz);
      path[0] = tree_.getRoot();
      unsigned level = 0;
      while (path[level] != nullptr && level < depth) {
        const unsigned child = octomap::computeChildIdx(key, static_cast<int>(depth - 1 - level));
        path[level + 1] = tree_.nodeChildExists(path[level], child) ? tree_.getNodeChild(path[level], child) : nullptr;
        ++level;
      }
      StampedNode* leaf = path[depth];
      if (level < depth || leaf == nullptr || leaf->stamp >= stamp) continue;
      const double deadline = leaf->stamp + config_.lifetime;
      if (deadline >= leaf->deadline) continue;
      for (StampedNode* node : path) node->deadline = std::min(node->deadline, deadline);
    }
  }
}

std::string TemporalOctomap::bandProblem(const std::vector<point3d>& points,
                                         const octomath::Pose6D& sensor_in_map) const {
  unsigned count = 0;
  double lowest = kNever, highest = -kNever;
  for (const point3d& point : points) {
    if (!isFinite(point) || point.norm() > config_.max_range) continue;
    const double z = sensor_in_map.transform(point).z();
    if (z >= config_.min_z - kBandSlack && z <= config_.max_z + kBandSlack) return "";
    ++count;
    lowest = std::min(lowest, z);
    highest = std::max(highest, z);
  }
  if (count == 0) return "";
  std::ostringstream message;
  message.precision(3);
  message << "all " << count << " of its points land at z = " << lowest << " to " << highest
          << " m in the map, more than " << kBandSlack << " m outside [~occupancy_min_z, ~occupancy_max_z] = ["
          << config_.min_z << ", " << config_.max_z << "] m";
  return message.str();
}

void TemporalOctomap::observe(const OcTreeKey& key, bool occupied, double stamp, bool lasting) {
  const size_t nodes_before = tree_.size();
  // Lazy: no pruning, so every observation keeps its own leaf (and stamp) at full depth.
  const StampedNode* leaf = tree_.updateNode(key, occupied ? tree_.getProbHitLog() : tree_.getProbMissLog(), true);
  if (tree_.size() != nodes_before) ++leaves_;
  // Stamp here rather than in updateNodeLogOdds, which updateNode skips for a saturated node.
  // Inner nodes keep a lower bound of the deadlines below them (an older, late cloud lowers it).
  const bool in_band = key[2] >= band_min_kz_ && key[2] <= band_max_kz_;
  // An occupied node not yet confirmed by enough scans lives one lifetime, in view or not (its
  // deadline is set, not raised: it may have been air kept by ~memory before).
  const bool unconfirmed = occupied && leaf->getLogOdds() < confirmed_log_odds_;
  const double keep =
      in_band && lasting && !unconfirmed ? (config_.memory == 0 ? kNever : config_.memory) : config_.lifetime;
  StampedNode* node = tree_.getRoot();
  for (int level = static_cast<int>(tree_.getTreeDepth()) - 1; level >= 0; --level) {
    node->deadline = std::min(node->deadline, stamp + keep);
    node = tree_.getNodeChild(node, octomap::computeChildIdx(key, level));
  }
  node->stamp = std::max(node->stamp, stamp);
  node->deadline = unconfirmed ? node->stamp + keep : std::max(node->deadline, node->stamp + keep);
  markDirty(key);
}

unsigned TemporalOctomap::expire(double now) {
  if (now + config_.lifetime < newest_stamp_) {  // the clock jumped back (a bag restarted): start over
    const unsigned removed = leaves_;
    tree_.clear();
    leaves_ = 0;
    newest_stamp_ = now_ = now;
    dirty_.clear();
    fresh_until_ = {};
    std::fill(map_.cells.begin(), map_.cells.end(), ProjectedMap::kUnknown);
    return removed;
  }
  now_ = std::max(now_, now);
  while (!fresh_until_.empty() && fresh_until_.top().first < now_) {
    dirty_.push_back(fresh_until_.top().second);
    fresh_until_.pop();
  }
  StampedNode* root = tree_.getRoot();
  if (root == nullptr) return 0;
  std::vector<OcTreeKey> expired;
  collectExpired(root, OcTreeKey(kCentreKey, kCentreKey, kCentreKey), 0, now, expired);
  for (const OcTreeKey& key : expired) {
    tree_.deleteNode(key);
    markDirty(key);
  }
  leaves_ -= static_cast<unsigned>(expired.size());
  if (leaves_ == 0) tree_.clear();  // an empty root would otherwise read as one huge pruned leaf
  return static_cast<unsigned>(expired.size());
}

double TemporalOctomap::collectExpired(StampedNode* node, const OcTreeKey& key, unsigned depth, double now,
                                       std::vector<OcTreeKey>& expired) {
  if (depth == tree_.getTreeDepth()) {
    if (node->deadline >= now) return node->deadline;
    expired.push_back(key);
    return kNever;
  }
  if (node->deadline >= now) return node->deadline;  // nothing below expires before its bound
  double oldest_kept = kNever;
  const key_type offset = kCentreKey >> (depth + 1);
  for (unsigned child = 0; child < 8; ++child) {
    if (!tree_.nodeChildExists(node, child)) continue;
    OcTreeKey child_key;
    octomap::computeChildKey(child, offset, key, child_key);
    oldest_kept = std::min(oldest_kept,
                           collectExpired(tree_.getNodeChild(node, child), child_key, depth + 1, now, expired));
  }
  node->deadline = oldest_kept;  // tighten the bound on the way up
  return oldest_kept;
}

void TemporalOctomap::markDirty(const OcTreeKey& key) {
  if (key[2] >= scan_min_kz_ && key[2] <= band_max_kz_) dirty_.push_back(columnId(key));
}

int8_t TemporalOctomap::columnValue(key_type kx, key_type ky, double* newest) const {
  bool observed = false;
  for (unsigned kz = scan_min_kz_; kz <= band_max_kz_; ++kz) {
    const StampedNode* node = tree_.search(OcTreeKey(kx, ky, kz));
    if (node == nullptr) continue;
    if (kz >= band_min_kz_ && tree_.isNodeOccupied(node)) return ProjectedMap::kOccupied;
    *newest = observed ? std::max(*newest, node->stamp) : node->stamp;
    observed = true;
  }
  if (!observed) return ProjectedMap::kUnknown;
  return *newest + config_.lifetime < now_ ? ProjectedMap::kRemembered : ProjectedMap::kFree;
}

const ProjectedMap& TemporalOctomap::project() {
  if (dirty_.empty()) return map_;
  std::sort(dirty_.begin(), dirty_.end());
  dirty_.erase(std::unique(dirty_.begin(), dirty_.end()), dirty_.end());
  key_type min_kx = dirty_.front() >> 16, max_kx = dirty_.back() >> 16, min_ky = 0xffff, max_ky = 0;
  for (const uint32_t column : dirty_) {
    min_ky = std::min<key_type>(min_ky, column & 0xffff);
    max_ky = std::max<key_type>(max_ky, column & 0xffff);
  }
  growGrid(min_kx, min_ky, max_kx, max_ky);
  const bool remembering = config_.memory != config_.lifetime;
  for (const uint32_t column : dirty_) {
    const key_type kx = column >> 16, ky = column & 0xffff;
    double newest = 0.0;
    const int8_t value = columnValue(kx, ky, &newest);
    map_.cells[static_cast<size_t>(ky - map_ky0_) * map_.width + (kx - map_kx0_)] = value;
    if (remembering && value == ProjectedMap::kFree) fresh_until_.emplace(newest + config_.lifetime, column);
  }
  dirty_.clear();
  return map_;
}

void TemporalOctomap::growGrid(key_type min_kx, key_type min_ky, key_type max_kx, key_type max_ky) {
  const bool empty = map_.width == 0;
  const unsigned old_max_kx = map_kx0_ + map_.width - 1, old_max_ky = map_ky0_ + map_.height - 1;
  if (!empty && min_kx >= map_kx0_ && min_ky >= map_ky0_ && max_kx <= old_max_kx && max_ky <= old_max_ky) return;
  // Grow by at least a quarter of the current size on each side that grows, so a map that
  // keeps growing is copied O(log size) times.
  const unsigned margin_x = std::max(kMinGridMargin, map_.width / 4);
  const unsigned margin_y = std::max(kMinGridMargin, map_.height / 4);
  auto lower = [](unsigned want, unsigned old, unsigned margin, bool fresh) -> unsigned {
    if (!fresh && want >= old) return old;
    return want > margin ? want - margin : 0;
  };
  auto upper = [](unsigned want, unsigned old, unsigned margin, bool fresh) -> unsigned {
    if (!fresh && want <= old) return old;
    return std::min(want + margin, 0xffffu);
  };
  const unsigned kx0 = lower(min_kx, map_kx0_, margin_x, empty), ky0 = lower(min_ky, map_ky0_, margin_y, empty);
  const unsigned kx1 = upper(max_kx, old_max_kx, margin_x, empty), ky1 = upper(max_ky, old_max_ky, margin_y, empty);
  ProjectedMap grown = map_;
  grown.width = kx1 - kx0 + 1;
  grown.height = ky1 - ky0 + 1;
  grown.cells.assign(static_cast<size_t>(grown.width) * grown.height, ProjectedMap::kUnknown);
  for (unsigned row = 0; row < map_.height; ++row) {
    std::copy_n(map_.cells.begin() + static_cast<size_t>(row) * map_.width, map_.width,
                grown.cells.begin() + static_cast<size_t>(row + map_ky0_ - ky0) * grown.width + (map_kx0_ - kx0));
  }
  grown.origin_x = (static_cast<double>(kx0) - kCentreKey) * config_.resolution;
  grown.origin_y = (static_cast<double>(ky0) - kCentreKey) * config_.resolution;
  map_ = std::move(grown);
  map_kx0_ = kx0;
  map_ky0_ = ky0;
}

std::vector<OccupiedVoxel> TemporalOctomap::occupiedVoxels(double now) const {
  std::vector<OccupiedVoxel> voxels;
  for (auto it = tree_.begin_leafs(), end = tree_.end_leafs(); it != end; ++it) {
    if (!tree_.isNodeOccupied(*it)) continue;
    const double remaining = std::clamp((it->stamp + config_.lifetime - now) / config_.lifetime, 0.0, 1.0);
    voxels.push_back({it.getX(), it.getY(), it.getZ(), it.getSize(), remaining, now - it->stamp > config_.lifetime});
  }
  return voxels;
}

}  // namespace safety_pipeline
