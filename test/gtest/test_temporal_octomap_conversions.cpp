// ROS messages -> core types: clouds (layouts, malformed ones naming the field), camera_info, tf.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "safety_pipeline/temporal_octomap_conversions.h"

namespace safety_pipeline {
namespace {

sensor_msgs::PointField field(const std::string& name, uint32_t offset, uint8_t datatype) {
  sensor_msgs::PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = datatype;
  f.count = 1;
  return f;
}

// An organised 2 x 2 cloud with fields x, y, z, confidence and 4 bytes of padding per point.
sensor_msgs::PointCloud2 goodCloud() {
  sensor_msgs::PointCloud2 cloud;
  cloud.height = 2;
  cloud.width = 2;
  cloud.point_step = 20;
  cloud.row_step = 40;
  cloud.fields = {field("x", 0, sensor_msgs::PointField::FLOAT32), field("y", 4, sensor_msgs::PointField::FLOAT32),
                  field("z", 8, sensor_msgs::PointField::FLOAT32),
                  field("confidence", 12, sensor_msgs::PointField::FLOAT32)};
  cloud.data.resize(80);
  for (int i = 0; i < 4; ++i) {
    const float values[4] = {static_cast<float>(i), static_cast<float>(10 + i), i == 3 ? NAN : 20.0f + i, 0.9f};
    std::memcpy(cloud.data.data() + i * 20, values, sizeof(values));
  }
  return cloud;
}

constexpr uint64_t kBudget = 1000;

void expectRejected(const sensor_msgs::PointCloud2& cloud, const std::string& reason, uint64_t max_points = kBudget) {
  try {
    cloudToPoints(cloud, max_points);
    ADD_FAILURE() << "accepted, expected: " << reason;
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find(reason), std::string::npos) << error.what();
  }
}

TEST(CloudToPoints, ReadsEveryPointOfAnOrganisedPaddedCloud) {
  const std::vector<octomap::point3d> points = cloudToPoints(goodCloud(), kBudget);
  ASSERT_EQ(points.size(), 4u);
  EXPECT_FLOAT_EQ(points[2].x(), 2.0f);
  EXPECT_FLOAT_EQ(points[2].y(), 12.0f);
  EXPECT_FLOAT_EQ(points[2].z(), 22.0f);
  EXPECT_TRUE(std::isnan(points[3].z()));  // kept: the core counts it
}

TEST(CloudToPoints, MalformedCloudsAreRejectedNamingTheField) {
  sensor_msgs::PointCloud2 cloud = goodCloud();
  cloud.fields.erase(cloud.fields.begin() + 2);
  expectRejected(cloud, "cloud has no field z");

  cloud = goodCloud();
  cloud.fields[1].datatype = sensor_msgs::PointField::FLOAT64;
  expectRejected(cloud, "cloud field y has datatype 8, not FLOAT32");

  cloud = goodCloud();
  cloud.fields[0].offset = 18;
  expectRejected(cloud, "cloud field x at offset 18 does not fit in point_step 20");

  cloud = goodCloud();
  cloud.data.pop_back();
  expectRejected(cloud, "cloud data size 79 is less than width x height x point_step = 2 x 2 x 20 = 80");

  cloud = goodCloud();
  cloud.data.push_back(0);
  expectRejected(cloud, "cloud data size 81 does not equal row_step 40 x height 2");

  cloud = goodCloud();
  cloud.row_step = 30;
  expectRejected(cloud, "cloud row_step 30 is less than width 2 x point_step 20");

  cloud = goodCloud();
  cloud.is_bigendian = !cloud.is_bigendian;
  expectRejected(cloud, "cloud is_bigendian");
}

TEST(CloudToPoints, CloudsOverTheBudgetAreRefusedBeforeAnythingIsRead) {
  // 4e9 rows of nothing: it once kept the node (and its map timer) busy for 13.5 s.
  sensor_msgs::PointCloud2 cloud;
  cloud.width = 0;
  cloud.height = 4000000000u;
  const auto start = std::chrono::steady_clock::now();
  expectRejected(cloud, "cloud width x height = 0 x 4000000000 is over the budget of ~max_points = 1000");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0.1);

  cloud = goodCloud();  // 4 points
  expectRejected(cloud, "cloud width x height = 2 x 2 is over the budget of ~max_points = 3", 3);
  EXPECT_EQ(cloudToPoints(cloud, 4).size(), 4u);

  // Declaring 2^32 x 2^32 points of 2^32 bytes overflows 64 bits: refused by the budget, not wrapped.
  cloud = goodCloud();
  cloud.width = cloud.height = cloud.point_step = cloud.row_step = 0xffffffffu;
  expectRejected(cloud, "is over the budget", 0xffffffffu);

  cloud = goodCloud();  // a huge point_step with no data behind it: refused before the fields are read
  cloud.point_step = 1u << 30;
  cloud.fields.clear();
  expectRejected(cloud, "cloud data size 80 is less than width x height x point_step = 2 x 2 x 1073741824");
}

TEST(CameraFromInfo, ReadsTheIntrinsicsAndRejectsBadOnes) {
  sensor_msgs::CameraInfo info;
  info.width = 640;
  info.height = 480;
  info.K = {400, 0, 320, 0, 410, 240, 0, 0, 1};
  const CameraModel camera = cameraFromInfo(info);
  EXPECT_DOUBLE_EQ(camera.fx, 400);
  EXPECT_DOUBLE_EQ(camera.fy, 410);
  EXPECT_DOUBLE_EQ(camera.cx, 320);
  EXPECT_DOUBLE_EQ(camera.cy, 240);
  EXPECT_EQ(camera.width, 640u);

  sensor_msgs::CameraInfo bad = info;
  bad.K[0] = 0;
  EXPECT_THROW(cameraFromInfo(bad), std::invalid_argument);
  bad = info;
  bad.K[5] = NAN;
  try {
    cameraFromInfo(bad);
    ADD_FAILURE() << "NaN K accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("K[5]"), std::string::npos) << error.what();
  }
  bad = info;
  bad.height = 0;
  EXPECT_THROW(cameraFromInfo(bad), std::invalid_argument);
}

TEST(PoseFromTransform, AppliesRotationThenTranslation) {
  geometry_msgs::Transform transform;
  transform.translation.x = 1;
  transform.translation.y = 2;
  transform.translation.z = 3;
  transform.rotation.z = std::sqrt(0.5);  // 90 degrees about z
  transform.rotation.w = std::sqrt(0.5);
  const octomap::point3d p = poseFromTransform(transform).transform(octomap::point3d(1, 0, 0));
  EXPECT_NEAR(p.x(), 1, 1e-6);
  EXPECT_NEAR(p.y(), 3, 1e-6);
  EXPECT_NEAR(p.z(), 3, 1e-6);
}

}  // namespace
}  // namespace safety_pipeline
