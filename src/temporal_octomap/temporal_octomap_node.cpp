// temporal_octomap: the thin roscpp node around safety_pipeline::TemporalOctomap.
// Clouds over ~max_points, malformed or with an implausible stamp are refused first; the others
// wait in a tf2_ros::MessageFilter for their transform to the map frame (dropped after
// ~transform_timeout), are inserted with the ground footprint of the camera, and the projection
// is published on insertion (at most ~max_publish_rate) and, when no map went out for
// 1 / ~publish_rate, by a timer (so expiry shows without clouds).
// Every callback logs and drops what it cannot handle; the node keeps serving.
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/message_filter.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "safety_pipeline/TemporalOctomapDebug.h"
#include "safety_pipeline/temporal_octomap.h"
#include "safety_pipeline/temporal_octomap_conversions.h"

namespace safety_pipeline {

namespace {

using Cloud = sensor_msgs::PointCloud2;
using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

constexpr double kLogPeriod = 5.0;     // s between repeated log lines of one kind
constexpr double kLongLifetime = 60.0;  // s; a longer ~lifetime gets a warning

// One private parameter, declared once: Params reads it by name (type, default, older names), and
// --print-parameters prints the table as JSON, from which scripts/param_tables writes
// config/temporal_octomap.yaml and the table of docs/nodes/temporal_octomap.md.
struct ParamSpec {
  std::string name;
  std::string type;                  // double, int or string
  double number;                     // the default of a double or an int
  std::string text;                  // the default of a string
  std::string doc;                   // one line
  std::string range;                 // the text of its range check
  std::vector<std::string> aliases;  // older names (the authors'); one that is set wins over the name
  std::string default_note;          // set: the default follows another parameter (the config leaves it out)
};

const std::vector<ParamSpec>& parameterTable() {
  static const TemporalOctomapConfig d;  // the core's defaults
  static const std::vector<ParamSpec> table = {
      {"resolution", "double", d.resolution, "", "m, voxel edge and grid cell", "in (0, 10] m", {"res"}, ""},
      {"sensor_model/hit", "double", d.prob_hit, "", "hit probability", "in (0.5, 1)", {}, ""},
      {"sensor_model/miss", "double", d.prob_miss, "", "miss probability", "in (0, 0.5)", {}, ""},
      {"sensor_model/min", "double", d.clamp_min, "",
       "lower clamping probability; a value in [0.5, 1) is replaced by the default with a warning (see below)",
       "in (0, 0.5)", {}, ""},
      {"sensor_model/max", "double", d.clamp_max, "", "upper clamping probability", "in (0.5, 1)", {}, ""},
      {"occupancy_threshold", "double", d.occupancy_threshold, "", "probability from which a voxel is occupied",
       "between ~sensor_model/min and ~sensor_model/max", {"Occupancy_Thres"}, ""},
      {"sensor_model/max_range", "double", d.max_range, "", "m from the sensor; farther points and ground are ignored",
       "> 0 m", {"max_range"}, ""},
      {"lifetime", "double", d.lifetime, "",
       "s; a node in the camera's view not re-observed within it is removed; above 60 s a warning says it is "
       "unsafe (the older names add up: decaytime/sec + 1e-9 x decaytime/nsec)",
       "> 0 s", {"decaytime/sec", "decaytime/nsec"}, ""},
      {"memory", "double", 120.0, "",
       "s a node out of the camera's view is kept after its last observation; = lifetime makes the expiry ignore "
       "the view (the expiry of the paper)",
       "0 (the whole flight) or >= ~lifetime s", {}, "120, or `lifetime` if longer"},
      {"memory_confirmation", "double", d.memory_confirmation, "",
       "occupancy probability an occupied node must reach (3 scans at sensor_model/hit 0.7) to be kept by ~memory; "
       "below it, it expires after ~lifetime in view or not, so a false detection of one frame is not remembered; "
       "above ~sensor_model/max, the node is confirmed at that clamp (with a warning)",
       "in [~occupancy_threshold, 1)", {}, ""},
      {"ground_z", "double", d.ground_z, "", "m, height of the ground plane of the footprint", "finite", {}, ""},
      {"footprint_height", "double", d.footprint_height, "",
       "m; a ground cell is in the observed footprint only when the column up to this height above it projects "
       "into the image (a standing person there is in view whole, so the detector could have seen them): "
       "0 counts every ground cell in the image, also where a person would be cut by the border",
       "finite and >= 0 m", {}, ""},
      {"occupancy_min_z", "double", d.min_z, "",
       "m, lower end of the height band of occupied voxels that project as 100", "finite", {"min_z"}, ""},
      {"occupancy_max_z", "double", d.max_z, "", "m, upper end of that band", "finite and > ~occupancy_min_z",
       {"max_z"}, ""},
      {"publish_rate", "double", 2.0, "",
       "Hz, timer that expires and publishes when no map went out for its period (expiry shows without clouds)",
       "in (0, 1000] Hz", {}, ""},
      {"max_publish_rate", "double", 30.0, "",
       "Hz, at most this often on insertion (above the camera's rate, so that every cloud of a 20 Hz camera gets "
       "its map)", "in (0, 1000] Hz", {}, ""},
      {"transform_timeout", "double", 0.5, "", "s a cloud waits for its transform to frame_id", "in (0, 60] s", {},
       ""},
      {"max_points", "int", 500000, "",
       "a cloud with more points, or a width or height above it, is refused; at about 18 ms per 10^5 points "
       "(bench_octomap) this bounds one cloud to about 0.1 s",
       ">= 1", {}, ""},
      {"max_stamp_lead", "double", 1.0, "", "s; a cloud stamped further ahead of now is refused",
       ">= 0 s and < ~lifetime (a cloud stamped further ahead would read as a clock jumping back)", {}, ""},
      {"max_stamp_age", "double", 10.0, "",
       "s; a cloud stamped further behind now is refused; under use_sim_time these are simulated seconds, so a "
       "simulation run much faster than real time ages a delayed cloud as fast, and may need more",
       "> 0 s", {}, ""},
      {"frame_id", "string", 0, "map", "map frame", "a frame name", {}, ""},
      {"camera_convention", "string", 0, "optical",
       "convention of the camera_info frame the footprint is cast from: `optical` (z forward, x right, y down) or "
       "`body` (a camera link, x forward, y left, z up), as the point cloud generator's", "one of optical, body",
       {}, ""},
  };
  return table;
}

const ParamSpec& spec(const std::string& name) {
  for (const ParamSpec& entry : parameterTable()) {
    if (entry.name == name) return entry;
  }
  throw std::logic_error("no parameter ~" + name + " in the table");
}

std::string jsonString(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string jsonNumber(const ParamSpec& entry) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.15g", entry.number);
  std::string number = buffer;
  if (entry.type == "double" && number.find_first_of(".e") == std::string::npos) number += ".0";
  return number;
}

// The table as a JSON list (--print-parameters).
void printParameters() {
  std::printf("[\n");
  const std::vector<ParamSpec>& table = parameterTable();
  for (size_t i = 0; i < table.size(); ++i) {
    const ParamSpec& p = table[i];
    std::string aliases;
    for (const std::string& alias : p.aliases) aliases += (aliases.empty() ? "" : ", ") + jsonString(alias);
    std::printf("  {\"name\": %s, \"kind\": %s, \"default\": %s, \"doc\": %s, \"expectation\": %s, "
                "\"aliases\": [%s], \"in_config\": %s, \"default_note\": %s}%s\n",
                jsonString(p.name).c_str(), jsonString(p.type).c_str(),
                (p.type == "string" ? jsonString(p.text) : jsonNumber(p)).c_str(), jsonString(p.doc).c_str(),
                jsonString(p.range).c_str(), aliases.c_str(), p.default_note.empty() ? "true" : "false",
                jsonString(p.default_note).c_str(), i + 1 < table.size() ? "," : "");
  }
  std::printf("]\n");
}

// Private parameters of the table: typed reads, an older name with one deprecation warning, names
// without effect with one warning saying why, and a warning for every private parameter nothing read.
class Params {
 public:
  explicit Params(const ros::NodeHandle& pnh) : pnh_(pnh) {}

  // ~name as a double (its default, or `fallback`), or, when its one older name is set, that
  // one's value with a deprecation warning. (lifetime's two older names add up: see readLifetime.)
  double number(const std::string& name) { return number(name, spec(name).number); }
  double number(const std::string& name, double fallback) {
    const double value = get(name, fallback, "double");
    const std::vector<std::string>& aliases = spec(name).aliases;
    // An older name set wins over the current one, which the config YAML always sets.
    if (aliases.size() != 1 || !has(aliases[0])) return value;
    const double older = get(aliases[0], fallback, "double");
    ROS_WARN("parameter ~%s is deprecated: read as ~%s = %g; set ~%s instead", aliases[0].c_str(), name.c_str(),
             older, name.c_str());
    return older;
  }
  int integer(const std::string& name) { return get(name, static_cast<int>(spec(name).number), "int"); }
  std::string text(const std::string& name) { return get(name, spec(name).text, "string"); }

  // ~name read as a double with no default in the table (an older name)
  double older(const std::string& name) { return get(name, 0.0, "double"); }

  void ignore(const std::string& name, const std::string& why) {
    if (has(name)) ROS_WARN("parameter ~%s has no effect in this node (%s); remove it", name.c_str(), why.c_str());
  }

  bool has(const std::string& name) {
    read_.insert(name);
    return pnh_.hasParam(name);
  }

  void warnUnknown() const {
    const std::string prefix = pnh_.getNamespace() + "/";
    std::vector<std::string> names;
    if (!ros::param::getParamNames(names)) return;
    for (const std::string& full : names) {
      if (full.compare(0, prefix.size(), prefix) != 0) continue;
      const std::string name = full.substr(prefix.size());
      if (read_.count(name) == 0) {
        ROS_WARN("parameter ~%s is not a parameter of %s: ignored (misspelt? see the node's documentation)",
                 name.c_str(), pnh_.getNamespace().c_str());
      }
    }
  }

 private:
  template <typename T>
  T get(const std::string& name, const T& fallback, const char* type) {
    read_.insert(name);
    T value = fallback;
    if (pnh_.hasParam(name) && !pnh_.getParam(name, value)) {
      throw std::invalid_argument("parameter ~" + name + " must be of type " + type);
    }
    return value;
  }

  ros::NodeHandle pnh_;
  std::set<std::string> read_;
};

// checkParameter with the range text of the table
void check(bool ok, const std::string& name, double value) { checkParameter(ok, name, value, spec(name).range); }

const char* failureReason(tf2_ros::FilterFailureReason reason) {
  switch (reason) {
    case tf2_ros::filter_failure_reasons::OutTheBack:
      return "it is older than the transforms in the tf buffer";
    default:  // EmptyFrameID cannot come: such clouds are refused before the filter
      return "the queue of clouds waiting for their transform is full";
  }
}

}  // namespace

class TemporalOctomapNode {
 public:
  TemporalOctomapNode(ros::NodeHandle& nh, ros::NodeHandle& pnh)
      : params_(pnh),
        octomap_(readConfig()),
        listener_(buffer_),
        filter_(buffer_, map_frame_, kWaitingClouds, nh) {
    filter_.registerCallback(&TemporalOctomapNode::onTransformable, this);
    filter_.registerFailureCallback([this](const sensor_msgs::PointCloud2ConstPtr& cloud,
                                           tf2_ros::FilterFailureReason reason) { onTransformFailure(cloud, reason); });
    map_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("projected_map", 1, true);
    marker_pub_ = nh.advertise<visualization_msgs::MarkerArray>("occupied_cells_vis_array", 1, true);
    debug_pub_ = pnh.advertise<TemporalOctomapDebug>("debug", 10);
    cloud_sub_ = nh.subscribe("PointCloud", 5, &TemporalOctomapNode::onCloud, this);
    info_sub_ = nh.subscribe("stereo/left/camera_info", 1, &TemporalOctomapNode::onCameraInfo, this);
    timer_ = nh.createTimer(ros::Duration(1.0 / publish_rate_), &TemporalOctomapNode::onTimer, this);
    params_.warnUnknown();
  }

 private:
  static constexpr uint32_t kWaitingClouds = 10;

  struct Waiting {
    ros::Time received;
    std::string frame;
    std::vector<octomap::point3d> points;
  };

  TemporalOctomapConfig readConfig() {
    TemporalOctomapConfig c;
    c.resolution = params_.number("resolution");
    c.prob_hit = params_.number("sensor_model/hit");
    c.prob_miss = params_.number("sensor_model/miss");
    c.clamp_min = params_.number("sensor_model/min");
    if (c.clamp_min >= 0.5 && c.clamp_min < 1) {  // the authors' 0.5
      ROS_WARN("parameter ~sensor_model/min = %g would keep a voxel seen free at probability >= %g, which "
               "~occupancy_threshold then reads as occupied (the whole observed ground an obstacle): using %g instead",
               c.clamp_min, c.clamp_min, TemporalOctomapConfig().clamp_min);
      c.clamp_min = TemporalOctomapConfig().clamp_min;
    }
    c.clamp_max = params_.number("sensor_model/max");
    c.occupancy_threshold = params_.number("occupancy_threshold");
    c.max_range = params_.number("sensor_model/max_range");
    c.lifetime = readLifetime();
    c.memory = params_.number("memory", std::max(spec("memory").number, c.lifetime));
    c.ground_z = params_.number("ground_z");
    c.memory_confirmation = params_.number("memory_confirmation");
    c.footprint_height = params_.number("footprint_height");
    c.min_z = params_.number("occupancy_min_z");
    c.max_z = params_.number("occupancy_max_z");
    validate(c);
    if (c.memory_confirmation > c.clamp_max && c.memory != c.lifetime) {
      ROS_WARN("parameter ~memory_confirmation = %g is above ~sensor_model/max = %g, which a node's occupancy never "
               "exceeds: a node is confirmed for ~memory once it reaches %g%s", c.memory_confirmation, c.clamp_max,
               c.clamp_max, c.clamp_max <= c.prob_hit ? ", in its first scan: one false detection is remembered" : "");
    }
    if (c.lifetime > kLongLifetime) {
      ROS_WARN("parameter ~lifetime = %g s is unsafe: ground seen free stays free for %g s although people may "
               "have walked onto it since, out of view, and people stay mapped that long after they left (the "
               "pipeline is tuned for %g s)", c.lifetime, c.lifetime, TemporalOctomapConfig().lifetime);
    }
    publish_rate_ = params_.number("publish_rate");
    check(publish_rate_ > 0 && publish_rate_ <= 1000, "publish_rate", publish_rate_);
    max_publish_rate_ = params_.number("max_publish_rate");
    check(max_publish_rate_ > 0 && max_publish_rate_ <= 1000, "max_publish_rate", max_publish_rate_);
    const double timeout = params_.number("transform_timeout");
    check(timeout > 0 && timeout <= 60, "transform_timeout", timeout);
    transform_timeout_ = ros::Duration(timeout);
    const int max_points = params_.integer("max_points");
    check(max_points >= 1, "max_points", max_points);
    max_points_ = static_cast<uint64_t>(max_points);
    max_stamp_lead_ = params_.number("max_stamp_lead");
    check(max_stamp_lead_ >= 0 && max_stamp_lead_ < c.lifetime, "max_stamp_lead", max_stamp_lead_);
    max_stamp_age_ = params_.number("max_stamp_age");
    check(max_stamp_age_ > 0 && std::isfinite(max_stamp_age_), "max_stamp_age", max_stamp_age_);
    map_frame_ = params_.text("frame_id");
    if (!map_frame_.empty() && map_frame_[0] == '/') map_frame_.erase(0, 1);  // tf2 frames have no leading slash
    if (map_frame_.empty()) throw std::invalid_argument("parameter ~frame_id = '' is out of range: must be a frame name");
    camera_convention_ = cameraConvention(params_.text("camera_convention"));
    // The authors' octomap_server names without an equivalent here.
    params_.ignore("latch", "projected_map is always latched, so a late subscriber gets the current map");
    params_.ignore("color_factor", "the markers are coloured by remaining lifetime");
    params_.ignore("publish_Markers_Topic", "the markers are published while someone subscribes");
    params_.ignore("publish_free_space", "free space is not drawn; projected_map holds it as 0");
    params_.ignore("min_x_size", "the grid grows with the observed area");
    params_.ignore("min_y_size", "the grid grows with the observed area");
    return c;
  }

  // ~lifetime, or the authors' ~decaytime/sec + ~decaytime/nsec (one deprecation warning).
  double readLifetime() {
    const double lifetime = params_.number("lifetime");
    const bool sec = params_.has("decaytime/sec"), nsec = params_.has("decaytime/nsec");
    if (!(sec || nsec)) return lifetime;   // the older names, when set, win over the config's ~lifetime
    const double older = params_.older("decaytime/sec") + 1e-9 * params_.older("decaytime/nsec");
    ROS_WARN("parameters ~decaytime/sec and ~decaytime/nsec are deprecated: read as ~lifetime = %g s; set ~lifetime "
             "instead", older);
    return older;
  }

  // Logs an error unless one of the same kind (its text without digits) went out within kLogPeriod.
  void logError(const std::string& text) {
    std::string kind;
    std::remove_copy_if(text.begin(), text.end(), std::back_inserter(kind), [](char c) { return std::isdigit(c); });
    if (last_error_.size() > 100) last_error_.clear();  // kinds named by hostile input stay bounded
    const ros::WallTime now = ros::WallTime::now();
    ros::WallTime& last = last_error_[kind];
    if (!last.isZero() && (now - last).toSec() < kLogPeriod) return;
    last = now;
    ROS_ERROR("%s", text.c_str());
  }

  // Runs a callback's body: whatever it throws is logged and the message dropped.
  template <typename Body>
  void guarded(const char* what, Body body) {
    try {
      body();
    } catch (const std::exception& error) {
      logError(std::string("temporal_octomap: dropped ") + what + ": unexpected error: " + error.what());
    }
  }

  // Raw clouds: implausible stamps, clouds over the budget and malformed ones are refused here
  // (naming the reason), before waiting for tf.
  void onCloud(const sensor_msgs::PointCloud2ConstPtr& cloud) {
    guarded("a cloud", [&] {
      dropTimedOut();
      const std::string dropped = "temporal_octomap: dropped cloud on " + cloud_sub_.getTopic() + ": ";
      const ros::Time now = ros::Time::now();
      const std::string stamp = stampProblem(cloud->header.stamp.toSec(), now.toSec(), max_stamp_lead_, max_stamp_age_);
      if (!stamp.empty()) return logError(dropped + stamp + "; the map is left as it was");
      if (cloud->header.frame_id.empty()) return logError(dropped + "it has no header.frame_id");
      Waiting waiting{now, cloud->header.frame_id, {}};
      try {
        waiting.points = cloudToPoints(*cloud, max_points_);
      } catch (const std::invalid_argument& error) {
        return logError(dropped + error.what());
      }
      waiting_[cloud.get()] = std::move(waiting);
      filter_.add(cloud);
    });
  }

  void onTransformFailure(const sensor_msgs::PointCloud2ConstPtr& cloud, tf2_ros::FilterFailureReason reason) {
    guarded("a cloud", [&] {
      if (waiting_.erase(cloud.get()) == 0) return;  // already dropped by the timeout
      reportDropped(cloud->header.frame_id, failureReason(reason));
    });
  }

  // Clouds whose transform has not arrived within the timeout: dropped (the filter may still
  // release them later; they are then ignored).
  void dropTimedOut() {
    const ros::Time now = ros::Time::now();
    for (auto it = waiting_.begin(); it != waiting_.end();) {
      if (now - it->second.received > transform_timeout_) {
        char why[64];
        std::snprintf(why, sizeof(why), "no transform within %.2f s", transform_timeout_.toSec());
        reportDropped(it->second.frame, why);
        it = waiting_.erase(it);
      } else {
        ++it;
      }
    }
  }

  // A cloud dropped while waiting for tf: a warning when tf knows a transform to the map (not at
  // the cloud's stamp), else the error that says which transform is missing and how to publish it.
  void reportDropped(const std::string& frame, const std::string& why) {
    std::string error;
    if (buffer_.canTransform(map_frame_, frame, ros::Time(0), &error)) {
      ROS_WARN_THROTTLE(kLogPeriod, "temporal_octomap: dropped a cloud in frame '%s': %s", frame.c_str(), why.c_str());
      return;
    }
    std::string missing;
    if (!buffer_._frameExists(map_frame_)) {
      missing = "nothing publishes frame '" + map_frame_ + "'";
    } else if (!buffer_._frameExists(frame)) {
      missing = "nothing publishes frame '" + frame + "'";
    } else {
      missing = "'" + map_frame_ + "' and '" + frame + "' are in separate tf trees";
    }
    logError("temporal_octomap: dropping every cloud in frame '" + frame + "': no transform to '" + map_frame_ +
             "' in tf (" + missing + "), so the map stays empty. The chain is " + map_frame_ +
             " -> base_link (the vehicle pose) -> camera mount -> optical frame. Fixes: safety_pipeline.launch's "
             "pose_tf:=true (or auto, the default: a node publishes " + map_frame_ + " -> base_link from "
             "mavros/local_position/pose, so that pose must come), or local_position/tf/send: true in MAVROS's "
             "px4_config.yaml (it ships false); and the camera mount base_link -> camera -> optical frame "
             "(safety_pipeline.launch's publish_camera_tf:=true, or a URDF)");
  }

  void onCameraInfo(const sensor_msgs::CameraInfoConstPtr& info) {
    guarded("a camera_info", [&] {
      try {
        camera_ = cameraFromInfo(*info);
      } catch (const std::invalid_argument& error) {
        return logError("temporal_octomap: ignored camera_info on " + info_sub_.getTopic() + ": " + error.what());
      }
      camera_frame_ = info->header.frame_id;
    });
  }

  void onTransformable(const sensor_msgs::PointCloud2ConstPtr& cloud) {
    guarded("a cloud", [&] { insert(cloud); });
  }

  void insert(const sensor_msgs::PointCloud2ConstPtr& cloud) {
    dropTimedOut();
    const auto found = waiting_.find(cloud.get());
    if (found == waiting_.end()) return;
    const std::vector<octomap::point3d> points = std::move(found->second.points);
    waiting_.erase(found);
    const ros::Time stamp = cloud->header.stamp;
    TemporalOctomapDebug debug;
    debug.header = cloud->header;

    auto start = Clock::now();
    octomath::Pose6D sensor_in_map;
    try {
      sensor_in_map = poseFromTransform(buffer_.lookupTransform(map_frame_, cloud->header.frame_id, stamp).transform);
    } catch (const tf2::TransformException& error) {
      ROS_WARN_THROTTLE(kLogPeriod, "temporal_octomap: dropped cloud: %s", error.what());
      return;
    }
    debug.transform_ms = msSince(start);
    const std::string off_band = octomap_.bandProblem(points, sensor_in_map);
    if (!off_band.empty()) {
      return logError(
          "temporal_octomap: dropped cloud in frame '" + cloud->header.frame_id + "': " + off_band +
          ". Is the frame in the camera convention of the points? They must be in an optical frame (REP 103: z "
          "forward, x right, y down, e.g. stereo_cam_optical); in a camera frame of body convention (x forward) the "
          "depth points forward and the map stays empty. Set safety_pipeline.launch's camera_convention (optical | "
          "body) to the convention of the images' frame; nothing of this cloud is inserted");
    }

    start = Clock::now();
    const octomap::KeySet ground = observedGround(cloud->header);
    debug.footprint_ms = msSince(start);

    start = Clock::now();
    const ScanStats stats = octomap_.insert(points, sensor_in_map, stamp.toSec(), ground);
    debug.insert_ms = msSince(start);
    debug.points_used = stats.used;
    debug.points_invalid = stats.invalid;
    debug.points_out_of_range = stats.out_of_range;
    if (stats.invalid > 0) {
      ROS_WARN_THROTTLE(kLogPeriod, "temporal_octomap: skipped %u NaN/inf points of %zu in a cloud", stats.invalid,
                        points.size());
    }

    start = Clock::now();
    debug.nodes_expired = expire(ros::Time::now());  // now, not the stamp: a late cloud is no clock jump
    debug.expire_ms = msSince(start);

    start = Clock::now();
    const ProjectedMap& map = octomap_.project();
    debug.projection_ms = msSince(start);
    debug.nodes = octomap_.leafCount();
    debug.map_width = map.width;
    debug.map_height = map.height;
    debug.total_ms = debug.transform_ms + debug.footprint_ms + debug.insert_ms + debug.expire_ms + debug.projection_ms;
    debug_pub_.publish(debug);

    // The timer's maps do not count: a cloud just after one still gets its own map.
    const ros::Time now = ros::Time::now();
    if (last_insertion_map_.isZero() || (now - last_insertion_map_).toSec() >= 1.0 / max_publish_rate_) {
      last_insertion_map_ = now;
      publish(stamp);
    }
  }

  // The ground the camera saw when the cloud was taken; empty (with a warning) without camera_info.
  octomap::KeySet observedGround(const std_msgs::Header& cloud_header) {
    if (!camera_) {
      ROS_WARN_THROTTLE(kLogPeriod, "temporal_octomap: no valid camera_info on %s yet: footprint not marked",
                        info_sub_.getTopic().c_str());
      return octomap::KeySet();
    }
    const std::string& frame = camera_frame_.empty() ? cloud_header.frame_id : camera_frame_;
    try {
      const auto camera_in_map = buffer_.lookupTransform(map_frame_, frame, cloud_header.stamp);
      return octomap_.footprint(*camera_, opticalPose(poseFromTransform(camera_in_map.transform), camera_convention_));
    } catch (const tf2::TransformException& error) {
      ROS_WARN_THROTTLE(kLogPeriod, "temporal_octomap: footprint not marked: %s", error.what());
      return octomap::KeySet();
    }
  }

  void onTimer(const ros::TimerEvent&) {
    guarded("a map update", [&] {
      dropTimedOut();
      const ros::Time now = ros::Time::now();
      if (now.isZero()) return;  // simulated time before the first /clock
      expire(now);
      publish(now);
    });
  }

  // Expires old nodes; says so when the clock jumped back by more than a lifetime (a restarted
  // bag or simulation), which clears the map.
  unsigned expire(const ros::Time& now) {
    const double newest = octomap_.newestStamp();
    if (now.toSec() + octomap_.config().lifetime < newest) {
      ROS_WARN("temporal_octomap: the clock went back from %.3f s to %.3f s (a restarted bag or simulation?): the "
               "map is cleared", newest, now.toSec());
    }
    return octomap_.expire(now.toSec());
  }

  void publish(const ros::Time& stamp) {
    timer_.setPeriod(ros::Duration(1.0 / publish_rate_));  // reset: the timer fires a period after this map
    const ProjectedMap& map = octomap_.project();  // a no-op when nothing changed since the last call
    nav_msgs::OccupancyGrid grid;
    grid.header.stamp = stamp;
    grid.header.frame_id = map_frame_;
    // map_load_time: the newest observation in the map (the timer publishes without new clouds),
    // so a consumer can tell a map that is still observed from one that only expires.
    grid.info.map_load_time = ros::Time(octomap_.newestStamp());
    grid.info.resolution = map.resolution;
    grid.info.width = map.width;
    grid.info.height = map.height;
    grid.info.origin.position.x = map.origin_x;
    grid.info.origin.position.y = map.origin_y;
    grid.info.origin.position.z = octomap_.config().ground_z;
    grid.info.origin.orientation.w = 1.0;
    grid.data = map.cells;
    map_pub_.publish(grid);
    if (marker_pub_.getNumSubscribers() > 0) publishMarkers(stamp);
  }

  // Occupied voxels coloured by remaining lifetime: red just observed, blue about to expire; grey
  // and half transparent when remembered (out of view, older than the lifetime, kept by ~memory).
  void publishMarkers(const ros::Time& stamp) {
    visualization_msgs::Marker cubes;
    cubes.header.stamp = stamp;
    cubes.header.frame_id = map_frame_;
    cubes.ns = "occupied_cells";
    cubes.type = visualization_msgs::Marker::CUBE_LIST;
    cubes.pose.orientation.w = 1.0;
    cubes.scale.x = cubes.scale.y = cubes.scale.z = octomap_.config().resolution;
    cubes.color.a = 1.0;
    for (const OccupiedVoxel& voxel : octomap_.occupiedVoxels(stamp.toSec())) {
      geometry_msgs::Point point;
      point.x = voxel.x;
      point.y = voxel.y;
      point.z = voxel.z;
      std_msgs::ColorRGBA color;
      if (voxel.remembered) {
        color.r = color.g = color.b = 0.6;
        color.a = 0.5;
      } else {
        color.r = voxel.remaining;
        color.b = 1.0 - voxel.remaining;
        color.a = 1.0;
      }
      cubes.points.push_back(point);
      cubes.colors.push_back(color);
    }
    cubes.action = cubes.points.empty() ? visualization_msgs::Marker::DELETE : visualization_msgs::Marker::ADD;
    visualization_msgs::MarkerArray array;
    array.markers.push_back(cubes);
    marker_pub_.publish(array);
  }

  Params params_;
  double publish_rate_ = 0, max_publish_rate_ = 0, max_stamp_lead_ = 0, max_stamp_age_ = 0;
  uint64_t max_points_ = 0;
  ros::Duration transform_timeout_;
  std::string map_frame_;
  CameraConvention camera_convention_ = CameraConvention::kOptical;  // set by readConfig, so declared before octomap_
  TemporalOctomap octomap_;
  tf2_ros::Buffer buffer_;
  tf2_ros::TransformListener listener_;
  tf2_ros::MessageFilter<Cloud> filter_;
  std::map<const Cloud*, Waiting> waiting_;  // clouds in the filter, by address, with their points
  std::optional<CameraModel> camera_;
  std::string camera_frame_;
  ros::Publisher map_pub_, marker_pub_, debug_pub_;
  ros::Subscriber cloud_sub_, info_sub_;
  ros::Timer timer_;
  ros::Time last_insertion_map_;  // when the last map of an insertion went out
  std::map<std::string, ros::WallTime> last_error_;  // by kind, see logError
};

}  // namespace safety_pipeline

int main(int argc, char** argv) {
  if (std::find(argv + 1, argv + argc, std::string("--print-parameters")) != argv + argc) {
    safety_pipeline::printParameters();  // no master needed
    return 0;
  }
  ros::init(argc, argv, "temporal_octomap");
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<safety_pipeline::TemporalOctomapNode> node;
  try {
    node = std::make_unique<safety_pipeline::TemporalOctomapNode>(nh, pnh);
  } catch (const std::invalid_argument& error) {
    ROS_FATAL("%s", error.what());
    return 2;
  }
  ros::spin();
  return 0;
}
