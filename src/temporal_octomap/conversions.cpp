#include "safety_pipeline/temporal_octomap_conversions.h"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace safety_pipeline {

namespace {

uint32_t floatFieldOffset(const sensor_msgs::PointCloud2& cloud, const std::string& name) {
  for (const sensor_msgs::PointField& field : cloud.fields) {
    if (field.name != name) continue;
    if (field.datatype != sensor_msgs::PointField::FLOAT32) {
      throw std::invalid_argument("cloud field " + name + " has datatype " + std::to_string(field.datatype) +
                                  ", not FLOAT32 (7)");
    }
    if (field.offset + sizeof(float) > cloud.point_step) {
      throw std::invalid_argument("cloud field " + name + " at offset " + std::to_string(field.offset) +
                                  " does not fit in point_step " + std::to_string(cloud.point_step));
    }
    return field.offset;
  }
  throw std::invalid_argument("cloud has no field " + name);
}

bool hostIsBigEndian() {
  const uint16_t probe = 1;
  uint8_t first;
  std::memcpy(&first, &probe, 1);
  return first == 0;
}

}  // namespace

std::vector<octomap::point3d> cloudToPoints(const sensor_msgs::PointCloud2& cloud, uint64_t max_points) {
  const uint64_t declared = static_cast<uint64_t>(cloud.width) * cloud.height;
  const std::string shape = std::to_string(cloud.width) + " x " + std::to_string(cloud.height);
  // The budget first: within it, declared x point_step cannot overflow.
  if (cloud.width > max_points || cloud.height > max_points || declared > max_points) {
    throw std::invalid_argument("cloud width x height = " + shape + " is over the budget of ~max_points = " +
                                std::to_string(max_points) + " points (and rows): raise ~max_points for larger clouds");
  }
  if (declared * cloud.point_step > cloud.data.size()) {
    throw std::invalid_argument("cloud data size " + std::to_string(cloud.data.size()) +
                                " is less than width x height x point_step = " + shape + " x " +
                                std::to_string(cloud.point_step) + " = " + std::to_string(declared * cloud.point_step));
  }
  const uint32_t offsets[3] = {floatFieldOffset(cloud, "x"), floatFieldOffset(cloud, "y"), floatFieldOffset(cloud, "z")};
  if (static_cast<uint64_t>(cloud.row_step) < static_cast<uint64_t>(cloud.width) * cloud.point_step) {
    throw std::invalid_argument("cloud row_step " + std::to_string(cloud.row_step) + " is less than width " +
                                std::to_string(cloud.width) + " x point_step " + std::to_string(cloud.point_step));
  }
  if (cloud.data.size() != static_cast<uint64_t>(cloud.row_step) * cloud.height) {
    throw std::invalid_argument("cloud data size " + std::to_string(cloud.data.size()) + " does not equal row_step " +
                                std::to_string(cloud.row_step) + " x height " + std::to_string(cloud.height));
  }
  if (static_cast<bool>(cloud.is_bigendian) != hostIsBigEndian()) {
    throw std::invalid_argument("cloud is_bigendian = " + std::to_string(cloud.is_bigendian) +
                                " differs from the host's byte order");
  }
  std::vector<octomap::point3d> points;
  points.reserve(static_cast<size_t>(cloud.width) * cloud.height);
  float xyz[3];
  for (uint32_t row = 0; row < cloud.height; ++row) {
    const uint8_t* point = cloud.data.data() + static_cast<size_t>(row) * cloud.row_step;
    for (uint32_t column = 0; column < cloud.width; ++column, point += cloud.point_step) {
      for (int axis = 0; axis < 3; ++axis) std::memcpy(&xyz[axis], point + offsets[axis], sizeof(float));
      points.emplace_back(xyz[0], xyz[1], xyz[2]);
    }
  }
  return points;
}

CameraModel cameraFromInfo(const sensor_msgs::CameraInfo& info) {
  for (size_t i = 0; i < info.K.size(); ++i) {
    if (!std::isfinite(info.K[i])) throw std::invalid_argument("camera_info K[" + std::to_string(i) + "] is not finite");
  }
  if (!(info.K[0] > 0)) throw std::invalid_argument("camera_info K[0] (fx) = " + std::to_string(info.K[0]) + " must be > 0");
  if (!(info.K[4] > 0)) throw std::invalid_argument("camera_info K[4] (fy) = " + std::to_string(info.K[4]) + " must be > 0");
  if (info.width == 0 || info.height == 0) {
    throw std::invalid_argument("camera_info width x height = " + std::to_string(info.width) + " x " +
                                std::to_string(info.height) + " must be > 0");
  }
  CameraModel camera;
  camera.fx = info.K[0];
  camera.fy = info.K[4];
  camera.cx = info.K[2];
  camera.cy = info.K[5];
  camera.width = info.width;
  camera.height = info.height;
  return camera;
}

octomath::Pose6D poseFromTransform(const geometry_msgs::Transform& transform) {
  const geometry_msgs::Vector3& t = transform.translation;
  const geometry_msgs::Quaternion& q = transform.rotation;
  return octomath::Pose6D(octomath::Vector3(t.x, t.y, t.z), octomath::Quaternion(q.w, q.x, q.y, q.z));
}

}  // namespace safety_pipeline
