// ROS message -> temporal octomap core types. Malformed input throws std::invalid_argument with
// a message naming the offending field; the node logs it and drops the message.
#ifndef SAFETY_PIPELINE_TEMPORAL_OCTOMAP_CONVERSIONS_H
#define SAFETY_PIPELINE_TEMPORAL_OCTOMAP_CONVERSIONS_H

#include <geometry_msgs/Transform.h>
#include <octomap/math/Pose6D.h>
#include <octomap/octomap_types.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/PointCloud2.h>

#include <vector>

#include "safety_pipeline/temporal_octomap.h"

namespace safety_pipeline {

// x, y, z of every point (organised or not); NaN / inf are kept for the core to count. First,
// before reading or allocating anything: width x height x point_step within the data, and width,
// height and width x height at most max_points (~max_points). Then requires float32 fields x, y, z
// inside point_step, row_step >= width x point_step, data size equal to row_step x height and the
// host's byte order.
std::vector<octomap::point3d> cloudToPoints(const sensor_msgs::PointCloud2& cloud, uint64_t max_points);

// Pinhole model from K and the image size; requires fx, fy > 0, width, height > 0, finite K.
CameraModel cameraFromInfo(const sensor_msgs::CameraInfo& info);

octomath::Pose6D poseFromTransform(const geometry_msgs::Transform& transform);

}  // namespace safety_pipeline

#endif  // SAFETY_PIPELINE_TEMPORAL_OCTOMAP_CONVERSIONS_H
