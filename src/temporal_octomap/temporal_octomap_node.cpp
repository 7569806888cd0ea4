// temporal_octomap: the thin roscpp node around safety_pipeline::TemporalOctomap.
// Clouds wait in a tf2_ros::MessageFilter for their transform to the map frame (dropped after
// ~transform_timeout), are inserted with the ground footprint of the camera, and the projection
// is published on insertion (at most ~max_publish_rate) and at ~publish_rate (so expiry shows).
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/message_filter.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <chrono>
#include <map>
#include <memory>
#include <optional>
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

template <typename T>
T readParam(const ros::NodeHandle& pnh, const std::string& name, const T& fallback, const char* type) {
  T value = fallback;
  if (pnh.hasParam(name) && !pnh.getParam(name, value)) {
    throw std::invalid_argument("parameter ~" + name + " must be of type " + type);
  }
  return value;
}

double readDouble(const ros::NodeHandle& pnh, const std::string& name, double fallback) {
  return readParam(pnh, name, fallback, "double");
}

const char* failureReason(tf2_ros::FilterFailureReason reason) {
  switch (reason) {
    case tf2_ros::filter_failure_reasons::OutTheBack:
      return "it is older than the transforms in the tf buffer";
    case tf2_ros::filter_failure_reasons::EmptyFrameID:
      return "its frame_id is empty";
    default:
      return "the queue of clouds waiting for their transform is full";
  }
}

}  // namespace

class TemporalOctomapNode {
 public:
  TemporalOctomapNode(ros::NodeHandle& nh, ros::NodeHandle& pnh)
      : octomap_(readConfig(pnh)),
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
  }

 private:
  static constexpr uint32_t kWaitingClouds = 10;

  struct Waiting {
    ros::Time received;
    std::vector<octomap::point3d> points;
  };

  TemporalOctomapConfig readConfig(const ros::NodeHandle& pnh) {
    TemporalOctomapConfig c;
    c.resolution = readDouble(pnh, "resolution", c.resolution);
    c.prob_hit = readDouble(pnh, "sensor_model/hit", c.prob_hit);
    c.prob_miss = readDouble(pnh, "sensor_model/miss", c.prob_miss);
    c.clamp_min = readDouble(pnh, "sensor_model/min", c.clamp_min);
    c.clamp_max = readDouble(pnh, "sensor_model/max", c.clamp_max);
    c.occupancy_threshold = readDouble(pnh, "occupancy_threshold", c.occupancy_threshold);
    c.max_range = readDouble(pnh, "max_range", c.max_range);
    c.lifetime = readDouble(pnh, "lifetime", c.lifetime);
    c.ground_z = readDouble(pnh, "ground_z", c.ground_z);
    c.min_z = readDouble(pnh, "min_z", c.min_z);
    c.max_z = readDouble(pnh, "max_z", c.max_z);
    validate(c);
    publish_rate_ = readDouble(pnh, "publish_rate", 2.0);
    checkParameter(publish_rate_ > 0 && publish_rate_ <= 1000, "publish_rate", publish_rate_, "in (0, 1000] Hz");
    max_publish_rate_ = readDouble(pnh, "max_publish_rate", 10.0);
    checkParameter(max_publish_rate_ > 0 && max_publish_rate_ <= 1000, "max_publish_rate", max_publish_rate_,
                   "in (0, 1000] Hz");
    const double timeout = readDouble(pnh, "transform_timeout", 0.5);
    checkParameter(timeout > 0 && timeout <= 60, "transform_timeout", timeout, "in (0, 60] s");
    transform_timeout_ = ros::Duration(timeout);
    map_frame_ = readParam<std::string>(pnh, "frame_id", "map", "string");
    if (!map_frame_.empty() && map_frame_[0] == '/') map_frame_.erase(0, 1);  // tf2 frames have no leading slash
    if (map_frame_.empty()) throw std::invalid_argument("parameter ~frame_id = '' is out of range: must be a frame name");
    return c;
  }

  // Raw clouds: malformed ones are rejected here (naming the field), before waiting for tf.
  void onCloud(const sensor_msgs::PointCloud2ConstPtr& cloud) {
    dropTimedOut();
    Waiting waiting{ros::Time::now(), {}};
    try {
      waiting.points = cloudToPoints(*cloud);
    } catch (const std::invalid_argument& error) {
      ROS_ERROR("temporal_octomap: dropped cloud on %s: %s", cloud_sub_.getTopic().c_str(), error.what());
      return;
    }
    waiting_[cloud.get()] = std::move(waiting);
    filter_.add(cloud);
  }

  void onTransformFailure(const sensor_msgs::PointCloud2ConstPtr& cloud, tf2_ros::FilterFailureReason reason) {
    if (waiting_.erase(cloud.get()) == 0) return;  // already dropped by the timeout
    ROS_WARN_THROTTLE(5.0, "temporal_octomap: dropped cloud in frame '%s' stamped %.3f: %s",
                      cloud->header.frame_id.c_str(), cloud->header.stamp.toSec(), failureReason(reason));
  }

  // Clouds whose transform has not arrived within the timeout: dropped with a warning (the
  // filter may still release them later; they are then ignored).
  void dropTimedOut() {
    const ros::Time now = ros::Time::now();
    for (auto it = waiting_.begin(); it != waiting_.end();) {
      if (now - it->second.received > transform_timeout_) {
        ROS_WARN_THROTTLE(5.0, "temporal_octomap: dropped a cloud: no transform to '%s' within %.2f s",
                          map_frame_.c_str(), transform_timeout_.toSec());
        it = waiting_.erase(it);
      } else {
        ++it;
      }
    }
  }

  void onCameraInfo(const sensor_msgs::CameraInfoConstPtr& info) {
    try {
      camera_ = cameraFromInfo(*info);
    } catch (const std::invalid_argument& error) {
      ROS_ERROR_THROTTLE(5.0, "temporal_octomap: ignored camera_info on %s: %s", info_sub_.getTopic().c_str(),
                         error.what());
      return;
    }
    camera_frame_ = info->header.frame_id;
  }

  void onTransformable(const sensor_msgs::PointCloud2ConstPtr& cloud) {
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
      ROS_WARN_THROTTLE(5.0, "temporal_octomap: dropped cloud: %s", error.what());
      return;
    }
    debug.transform_ms = msSince(start);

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
      ROS_WARN_THROTTLE(5.0, "temporal_octomap: skipped %u NaN/inf points of %zu in a cloud", stats.invalid,
                        points.size());
    }

    start = Clock::now();
    debug.nodes_expired = octomap_.expire(stamp.toSec());
    debug.expire_ms = msSince(start);

    start = Clock::now();
    const ProjectedMap& map = octomap_.project();
    debug.projection_ms = msSince(start);
    debug.nodes = octomap_.leafCount();
    debug.map_width = map.width;
    debug.map_height = map.height;
    debug.total_ms = debug.transform_ms + debug.footprint_ms + debug.insert_ms + debug.expire_ms + debug.projection_ms;
    debug_pub_.publish(debug);

    const ros::Time now = ros::Time::now();
    if (last_publish_.isZero() || (now - last_publish_).toSec() >= 1.0 / max_publish_rate_) publish(stamp);
  }

  // The ground the camera saw when the cloud was taken; empty (with a warning) without camera_info.
  octomap::KeySet observedGround(const std_msgs::Header& cloud_header) {
    if (!camera_) {
      ROS_WARN_THROTTLE(5.0, "temporal_octomap: no valid camera_info on %s yet: footprint not marked",
                        info_sub_.getTopic().c_str());
      return octomap::KeySet();
    }
    const std::string& frame = camera_frame_.empty() ? cloud_header.frame_id : camera_frame_;
    try {
      const auto camera_in_map = buffer_.lookupTransform(map_frame_, frame, cloud_header.stamp);
      return octomap_.footprint(*camera_, poseFromTransform(camera_in_map.transform));
    } catch (const tf2::TransformException& error) {
      ROS_WARN_THROTTLE(5.0, "temporal_octomap: footprint not marked: %s", error.what());
      return octomap::KeySet();
    }
  }

  void onTimer(const ros::TimerEvent&) {
    dropTimedOut();
    const ros::Time now = ros::Time::now();
    if (now.isZero()) return;  // simulated time before the first /clock
    octomap_.expire(now.toSec());
    publish(now);
  }

  void publish(const ros::Time& stamp) {
    last_publish_ = ros::Time::now();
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

  // Occupied voxels coloured by remaining lifetime: red just observed, blue about to expire.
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
      color.r = voxel.remaining;
      color.b = 1.0 - voxel.remaining;
      color.a = 1.0;
      cubes.points.push_back(point);
      cubes.colors.push_back(color);
    }
    cubes.action = cubes.points.empty() ? visualization_msgs::Marker::DELETE : visualization_msgs::Marker::ADD;
    visualization_msgs::MarkerArray array;
    array.markers.push_back(cubes);
    marker_pub_.publish(array);
  }

  double publish_rate_ = 0, max_publish_rate_ = 0;
  ros::Duration transform_timeout_;
  std::string map_frame_;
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
  ros::Time last_publish_;
};

}  // namespace safety_pipeline

int main(int argc, char** argv) {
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
