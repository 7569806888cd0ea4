// The temporal octomap core: insertion, lifetime expiry on a controlled clock (and the view-aware
// expiry of ~memory), projection values and their incremental upkeep, footprint geometry, bad
// input and parameter checks.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "safety_pipeline/temporal_octomap.h"

namespace safety_pipeline {
namespace {

using octomap::point3d;

TemporalOctomapConfig testConfig() {
  TemporalOctomapConfig config;
  config.resolution = 0.5;
  config.lifetime = 5.0;
  config.max_range = 30.0;
  config.footprint_height = 0.0;  // the footprint is the image on the ground (FootprintLeavesOutTheBorderBand)
  return config;
}

// Optical frame of a camera at (x, y, height) looking straight down: x right = map +x,
// y down = map -y, z forward = map -z (180 degrees about x).
octomath::Pose6D nadirCamera(double x, double y, double height) {
  return octomath::Pose6D(octomath::Vector3(x, y, height), octomath::Quaternion(0, 1, 0, 0));
}

// A map point seen from nadirCamera(cx, cy, height), in the optical frame.
point3d inCamera(const point3d& map_point, double cx, double cy, double height) {
  return point3d(map_point.x() - cx, -(map_point.y() - cy), height - map_point.z());
}

CameraModel vga() {
  CameraModel camera;
  camera.fx = camera.fy = 320;
  camera.cx = 320;
  camera.cy = 240;
  camera.width = 640;
  camera.height = 480;
  return camera;
}

const StampedNode* voxel(const TemporalOctomap& octomap, double x, double y, double z) {
  return octomap.tree().search(x, y, z);
}

TEST(TemporalOctomap, InsertionMarksTheEndVoxelOccupiedAndTheRayFree) {
  TemporalOctomap octomap(testConfig());
  const point3d person(2.2, -1.3, 1.1);
  const ScanStats stats = octomap.insert({inCamera(person, 0, 0, 10)}, nadirCamera(0, 0, 10), 100.0);
  EXPECT_EQ(stats.used, 1u);
  EXPECT_EQ(stats.invalid, 0u);

  const StampedNode* end = voxel(octomap, 2.2, -1.3, 1.1);
  ASSERT_NE(end, nullptr);
  EXPECT_TRUE(octomap.tree().isNodeOccupied(end));
  EXPECT_DOUBLE_EQ(end->stamp, 100.0);
  const StampedNode* midway = voxel(octomap, 1.1, -0.65, 5.55);
  ASSERT_NE(midway, nullptr);
  EXPECT_FALSE(octomap.tree().isNodeOccupied(midway));
  EXPECT_EQ(voxel(octomap, 2.2, 1.3, 1.1), nullptr);  // never on a ray
  EXPECT_EQ(voxel(octomap, 2.2, -1.3, 0.4), nullptr);  // behind the person
  EXPECT_EQ(octomap.leafCount(), octomap.tree().getNumLeafNodes());
  EXPECT_GT(octomap.leafCount(), 10u);  // the free ray of ~18 voxels plus the end voxel
}

TEST(TemporalOctomap, NodesExpireAfterTheLifetimeOfTheirLastObservation) {
  TemporalOctomap octomap(testConfig());
  const point3d a(1, 1, 1), b(-3, 2, 1);
  octomap.insert({inCamera(a, 0, 0, 10)}, nadirCamera(0, 0, 10), 100.0);
  octomap.insert({inCamera(b, 0, 0, 10)}, nadirCamera(0, 0, 10), 103.0);

  EXPECT_EQ(octomap.expire(104.9), 0u);
  EXPECT_NE(voxel(octomap, 1, 1, 1), nullptr);
  EXPECT_GT(octomap.expire(105.1), 0u);  // a's voxels, but for those near the camera that b's ray shares
  EXPECT_EQ(voxel(octomap, 1, 1, 1), nullptr);
  ASSERT_NE(voxel(octomap, -3, 2, 1), nullptr);
  EXPECT_EQ(octomap.leafCount(), octomap.tree().getNumLeafNodes());

  octomap.insert({inCamera(b, 0, 0, 10)}, nadirCamera(0, 0, 10), 106.0);  // re-observed
  octomap.expire(110.5);
  EXPECT_NE(voxel(octomap, -3, 2, 1), nullptr);
  octomap.expire(111.1);
  EXPECT_EQ(octomap.leafCount(), 0u);
  EXPECT_EQ(octomap.tree().size(), 0u);
}

TEST(TemporalOctomap, SaturatedNodesAreRestampedWhenReobserved) {
  // octomap's updateNode returns early for a node already at the clamping bound; its stamp
  // must move all the same, or a person standing still would expire while in view.
  TemporalOctomap octomap(testConfig());
  const point3d person(0.3, 0.3, 1.2);
  for (int t = 0; t <= 20; ++t) octomap.insert({inCamera(person, 0, 0, 10)}, nadirCamera(0, 0, 10), t);
  const StampedNode* node = voxel(octomap, 0.3, 0.3, 1.2);
  ASSERT_NE(node, nullptr);
  EXPECT_FLOAT_EQ(node->getLogOdds(), octomap.tree().getClampingThresMaxLog());
  EXPECT_EQ(octomap.expire(24.0), 0u);
  EXPECT_NE(voxel(octomap, 0.3, 0.3, 1.2), nullptr);
  EXPECT_GT(octomap.expire(25.5), 0u);
  EXPECT_EQ(octomap.leafCount(), 0u);
}

TEST(TemporalOctomap, LateCloudNeverShortensALifetimeNorHidesFromExpiry) {
  TemporalOctomap octomap(testConfig());
  const point3d person(4, 4, 1);
  octomap.insert({inCamera(person, 0, 0, 10)}, nadirCamera(0, 0, 10), 50.0);
  octomap.expire(50.0);  // tightens the inner bounds to 50
  octomap.insert({inCamera(person, 0, 0, 10)}, nadirCamera(0, 0, 10), 48.0);  // arrives late
  EXPECT_DOUBLE_EQ(voxel(octomap, 4, 4, 1)->stamp, 50.0);
  const point3d other(-4, -4, 1);
  octomap.insert({inCamera(other, 0, 0, 10)}, nadirCamera(0, 0, 10), 44.0);  // much later
  octomap.expire(49.5);
  EXPECT_EQ(voxel(octomap, -4, -4, 1), nullptr);
  EXPECT_NE(voxel(octomap, 4, 4, 1), nullptr);
  EXPECT_DOUBLE_EQ(octomap.newestStamp(), 50.0);  // late clouds leave the newest observation alone
}

TEST(TemporalOctomap, NewestStampFollowsInsertionsNotExpiry) {
  TemporalOctomap octomap(testConfig());
  EXPECT_DOUBLE_EQ(octomap.newestStamp(), 0.0);
  octomap.insert({}, nadirCamera(0, 0, 10), 7.0);  // an empty cloud is an observation too
  EXPECT_DOUBLE_EQ(octomap.newestStamp(), 7.0);
  octomap.expire(20.0);  // the timer expiring without clouds: the map does not get newer
  EXPECT_DOUBLE_EQ(octomap.newestStamp(), 7.0);
}

TEST(TemporalOctomap, ClockJumpingBackClearsTheMap) {
  TemporalOctomap octomap(testConfig());
  octomap.insert({inCamera(point3d(1, 1, 1), 0, 0, 10)}, nadirCamera(0, 0, 10), 1000.0);
  octomap.project();
  EXPECT_GT(octomap.expire(10.0), 0u);
  EXPECT_EQ(octomap.leafCount(), 0u);
  EXPECT_EQ(octomap.project().at(1, 1), ProjectedMap::kUnknown);
}

TEST(TemporalOctomap, ProjectionIsOccupiedObservedFreeOrUnknown) {
  TemporalOctomapConfig config = testConfig();
  config.max_z = 3.0;
  TemporalOctomap octomap(config);
  const octomath::Pose6D camera = nadirCamera(0, 0, 10);
  const std::vector<point3d> points = {inCamera(point3d(2.1, 1.1, 1.0), 0, 0, 10),
                                       inCamera(point3d(-2.1, 2.1, 5.0), 0, 0, 10)};  // above max_z
  octomap.insert(points, camera, 10.0, octomap.footprint(vga(), camera));
  const ProjectedMap& map = octomap.project();
  EXPECT_EQ(map.at(2.1, 1.1), ProjectedMap::kOccupied);
  EXPECT_EQ(map.at(-2.1, 2.1), ProjectedMap::kFree);  // seen, but nothing in [min_z, max_z]
  EXPECT_EQ(map.at(-5.0, -5.0), ProjectedMap::kFree);   // footprint
  EXPECT_EQ(map.at(9.9, 0.0), ProjectedMap::kFree);     // footprint edge: x within 10 m
  EXPECT_EQ(map.at(10.1, 0.0), ProjectedMap::kUnknown);  // just outside the image
  EXPECT_EQ(map.at(200.0, 0.0), ProjectedMap::kUnknown);  // outside the grid
  EXPECT_DOUBLE_EQ(map.resolution, 0.5);
  EXPECT_EQ(map.cells.size(), static_cast<size_t>(map.width) * map.height);
  // The grid covers the footprint and grows when the camera moves on.
  EXPECT_LE(map.origin_x, -10.0);
  const unsigned width = map.width;
  const octomath::Pose6D moved = nadirCamera(60, 0, 10);
  octomap.insert({}, moved, 11.0, octomap.footprint(vga(), moved));
  EXPECT_GT(octomap.project().width, width);
  EXPECT_EQ(octomap.project().at(60, 0), ProjectedMap::kFree);
  EXPECT_EQ(octomap.project().at(2.1, 1.1), ProjectedMap::kOccupied);

  octomap.expire(15.5);  // the first frame expires, the second is still in its lifetime
  EXPECT_EQ(octomap.project().at(2.1, 1.1), ProjectedMap::kUnknown);
  EXPECT_EQ(octomap.project().at(-5.0, -5.0), ProjectedMap::kUnknown);
  EXPECT_EQ(octomap.project().at(60, 0), ProjectedMap::kFree);
}

// The projection computed from scratch, from every leaf of the tree.
std::vector<int8_t> fullProjection(const TemporalOctomap& octomap, const ProjectedMap& map) {
  std::vector<int8_t> cells(map.cells.size(), ProjectedMap::kUnknown);
  const TemporalOctomapConfig& c = octomap.config();
  const StampedOcTree& tree = octomap.tree();
  const double low = tree.keyToCoord(std::min(tree.coordToKey(c.ground_z), tree.coordToKey(c.min_z)));
  const double band_low = tree.keyToCoord(tree.coordToKey(c.min_z));
  const double band_high = tree.keyToCoord(tree.coordToKey(c.max_z));
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const double z = it.getZ();
    if (z < low - 1e-6 || z > band_high + 1e-6) continue;
    const int col = static_cast<int>(std::floor((it.getX() - map.origin_x) / map.resolution));
    const int row = static_cast<int>(std::floor((it.getY() - map.origin_y) / map.resolution));
    EXPECT_TRUE(col >= 0 && row >= 0 && col < static_cast<int>(map.width) && row < static_cast<int>(map.height));
    int8_t& cell = cells[static_cast<size_t>(row) * map.width + col];
    if (z >= band_low - 1e-6 && tree.isNodeOccupied(*it)) {
      cell = ProjectedMap::kOccupied;
    } else if (cell == ProjectedMap::kUnknown) {
      cell = ProjectedMap::kFree;
    }
  }
  return cells;
}

TEST(TemporalOctomap, IncrementalProjectionEqualsAFullProjection) {
  TemporalOctomapConfig config = testConfig();
  config.lifetime = config.memory = 2.0;
  TemporalOctomap octomap(config);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> spread(-8.0, 8.0), height(0.0, 2.0);
  for (int frame = 0; frame < 60; ++frame) {
    const double t = frame * 0.1, cx = 1.5 * frame, cy = 10.0 * std::sin(frame * 0.2);
    const octomath::Pose6D camera = nadirCamera(cx, cy, 10);
    std::vector<point3d> points;
    for (int i = 0; i < 30; ++i) {
      points.push_back(inCamera(point3d(cx + spread(random), cy + spread(random), height(random)), cx, cy, 10));
    }
    octomap.insert(points, camera, t, octomap.footprint(vga(), camera));
    octomap.expire(t);
    if (frame % 7 == 0) {
      const ProjectedMap& map = octomap.project();
      ASSERT_EQ(map.cells, fullProjection(octomap, map)) << "frame " << frame;
    }
  }
  octomap.expire(100.0);
  const ProjectedMap& map = octomap.project();
  EXPECT_EQ(map.cells, std::vector<int8_t>(map.cells.size(), ProjectedMap::kUnknown));
}

// The ground cells' centres span x in [lo_x, hi_x] and y in [lo_y, hi_y], all on the ground voxel at ground_z = 0.
void expectExtent(const TemporalOctomap& octomap, const octomap::KeySet& cells, double lo_x, double hi_x, double lo_y,
                  double hi_y) {
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const octomap::OcTreeKey& key : cells) {
    const point3d centre = octomap.tree().keyToCoord(key);
    EXPECT_NEAR(centre.z(), 0.25, 1e-6);
    x0 = std::min<double>(x0, centre.x());
    x1 = std::max<double>(x1, centre.x());
    y0 = std::min<double>(y0, centre.y());
    y1 = std::max<double>(y1, centre.y());
  }
  EXPECT_NEAR(x0, lo_x, 1e-4);
  EXPECT_NEAR(x1, hi_x, 1e-4);
  EXPECT_NEAR(y0, lo_y, 1e-4);
  EXPECT_NEAR(y1, hi_y, 1e-4);
}

TEST(TemporalOctomap, FootprintOfANadirCameraIsTheImageRectangleOnTheGround) {
  TemporalOctomap octomap(testConfig());
  // 640 x 480, f = 320 px at 10 m: 20 m x 15 m on the ground, centred under the camera.
  const octomap::KeySet cells = octomap.footprint(vga(), nadirCamera(10, 20, 10));
  EXPECT_EQ(cells.size(), 40u * 30u);
  expectExtent(octomap, cells, 0.25, 19.75, 12.75, 27.25);
}

TEST(TemporalOctomap, OpticalPoseTurnsTheBodyAxesIntoTheOpticalOnes) {
  const octomath::Pose6D identity;
  const octomath::Pose6D optical = opticalPose(identity, CameraConvention::kBody);
  const auto expectNear = [](const point3d& a, const point3d& b) { EXPECT_LT((a - b).norm(), 1e-6) << a << " vs " << b; };
  expectNear(optical.rot().rotate(point3d(0, 0, 1)), point3d(1, 0, 0));   // optical z forward = body x
  expectNear(optical.rot().rotate(point3d(1, 0, 0)), point3d(0, -1, 0));  // optical x right = body -y
  expectNear(optical.rot().rotate(point3d(0, 1, 0)), point3d(0, 0, -1));  // optical y down = body -z
  const octomath::Pose6D camera = nadirCamera(1, 2, 3);
  expectNear(opticalPose(camera, CameraConvention::kOptical).rot().rotate(point3d(0, 0, 1)), point3d(0, 0, -1));
  EXPECT_EQ(cameraConvention("body"), CameraConvention::kBody);
  EXPECT_EQ(cameraConvention("optical"), CameraConvention::kOptical);
  EXPECT_THROW(cameraConvention("Body"), std::invalid_argument);
}

TEST(TemporalOctomap, FootprintOfANadirCameraLinkOfBodyConventionIsItsImageOnTheGround) {
  TemporalOctomap octomap(testConfig());
  // A camera link (x forward) pitched 90 degrees down: the image's rows run along map -x and its
  // columns along map -y, so 640 x 480 px at f = 320 px from 10 m is 15 m in x by 20 m in y.
  const double half = std::sqrt(0.5);
  const octomath::Pose6D link(octomath::Vector3(10, 20, 10), octomath::Quaternion(half, 0, half, 0));
  const octomap::KeySet cells = octomap.footprint(vga(), opticalPose(link, CameraConvention::kBody));
  EXPECT_EQ(cells.size(), 30u * 40u);
  expectExtent(octomap, cells, 2.75, 17.25, 10.25, 29.75);
  // Read as an optical frame, the same pose looks at the horizon: no ground under the vehicle.
  EXPECT_EQ(octomap.footprint(vga(), link).count(octomap.tree().coordToKey(point3d(10.25, 20.25, testConfig().ground_z))), 0u);
}

TEST(TemporalOctomap, FootprintLeavesOutTheBorderBandWhereAPersonWouldBeCut) {
  TemporalOctomapConfig config = testConfig();
  config.footprint_height = 1.8;
  config.memory = 0.0;  // out of view: kept for the whole flight
  TemporalOctomap octomap(config);
  // From 10 m a column 1.8 m tall is whole in the image where its top is: the image at 8.2 m
  // covers 16.4 m x 12.3 m, so cell centres within 8.2 m in x and 6.15 m in y of the camera.
  const octomap::KeySet cells = octomap.footprint(vga(), nadirCamera(10, 20, 10));
  EXPECT_EQ(cells.size(), 32u * 24u);
  expectExtent(octomap, cells, 2.25, 17.75, 14.25, 25.75);
  // A person standing in the band keeps its state: the camera never had them whole in view.
  const octomath::Pose6D camera = nadirCamera(0, 0, 10);
  const point3d edge_person(9.1, 0.1, 1.0);  // feet 9.1 m out (image edge at 10 m), head beyond it
  for (double t : {0.8, 0.9, 1.0}) {  // three scans: confirmed (memory_confirmation)
    octomap.insert({inCamera(edge_person, 0, 0, 10)}, camera, t, octomap.footprint(vga(), camera));
  }
  for (double t = 2.0; t <= 9.0; t += 1.0) octomap.insert({}, camera, t, octomap.footprint(vga(), camera));
  octomap.expire(9.0);
  EXPECT_EQ(octomap.project().at(9.1, 0.1), ProjectedMap::kOccupied);
  EXPECT_EQ(octomap.project().at(4.1, 0.1), ProjectedMap::kFree);
}

TEST(TemporalOctomap, FootprintOfATiltedCameraStopsAtMaxRange) {
  TemporalOctomapConfig config = testConfig();
  config.max_range = 20.0;
  TemporalOctomap octomap(config);
  // Looking 30 degrees below the horizon toward +y: the upper image rows see the sky.
  const octomath::Pose6D camera(octomath::Vector3(0, 0, 10), octomath::Quaternion(octomath::Vector3(-2 * M_PI / 3, 0, 0)));
  const point3d forward = camera.rot().rotate(point3d(0, 0, 1));
  ASSERT_NEAR(forward.y(), std::cos(M_PI / 6), 1e-5);
  ASSERT_NEAR(forward.z(), -std::sin(M_PI / 6), 1e-5);
  const octomap::KeySet cells = octomap.footprint(vga(), camera);
  ASSERT_FALSE(cells.empty());
  double farthest = 0, nearest_y = 1e9;
  for (const octomap::OcTreeKey& key : cells) {
    const point3d centre = octomap.tree().keyToCoord(key);
    farthest = std::max<double>(farthest, std::hypot(centre.x(), centre.y()));
    nearest_y = std::min<double>(nearest_y, centre.y());
  }
  const double ground_radius = std::sqrt(20.0 * 20.0 - 10.0 * 10.0);
  EXPECT_LE(farthest, ground_radius);
  EXPECT_GT(farthest, ground_radius - 1.0);
  // The lowest image row looks 30 + 36.9 degrees below the horizon: the ground from there on.
  EXPECT_NEAR(nearest_y, 10.0 / std::tan(M_PI / 6 + std::atan(240.0 / 320.0)), 0.5);

  EXPECT_TRUE(octomap.footprint(vga(), nadirCamera(0, 0, 25)).empty());   // ground beyond max_range
  EXPECT_TRUE(octomap.footprint(vga(), nadirCamera(0, 0, -1)).empty());   // below the ground
}

TEST(TemporalOctomap, EmptyCloudStillMarksTheFootprint) {
  TemporalOctomap octomap(testConfig());
  const octomath::Pose6D camera = nadirCamera(0, 0, 10);
  const ScanStats stats = octomap.insert({}, camera, 1.0, octomap.footprint(vga(), camera));
  EXPECT_EQ(stats.used, 0u);
  EXPECT_EQ(octomap.leafCount(), 1200u);
  EXPECT_EQ(octomap.project().at(3, 3), ProjectedMap::kFree);
}

TEST(TemporalOctomap, NonFinitePointsAreSkippedAndCounted) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const point3d valid = inCamera(point3d(1, 2, 1), 0, 0, 10);
  TemporalOctomap octomap(testConfig()), reference(testConfig());
  const ScanStats stats = octomap.insert(
      {point3d(nan, 0, 5), valid, point3d(0, inf, 5), point3d(0, 0, -inf), point3d(0, 0, 31)}, nadirCamera(0, 0, 10), 1.0);
  EXPECT_EQ(stats.used, 1u);
  EXPECT_EQ(stats.invalid, 3u);
  EXPECT_EQ(stats.out_of_range, 1u);  // 31 m > max_range: no end voxel and no free ray
  reference.insert({valid}, nadirCamera(0, 0, 10), 1.0);
  EXPECT_EQ(octomap.leafCount(), reference.leafCount());
  EXPECT_TRUE(octomap.tree().isNodeOccupied(voxel(octomap, 1, 2, 1)));
}

TEST(TemporalOctomap, OccupiedVoxelsCarryTheirRemainingLifetime) {
  TemporalOctomap octomap(testConfig());
  octomap.insert({inCamera(point3d(1, 1, 1), 0, 0, 10)}, nadirCamera(0, 0, 10), 10.0);
  octomap.insert({inCamera(point3d(-1, -1, 1), 0, 0, 10)}, nadirCamera(0, 0, 10), 12.0);
  const std::vector<OccupiedVoxel> voxels = octomap.occupiedVoxels(13.0);
  ASSERT_EQ(voxels.size(), 2u);
  for (const OccupiedVoxel& v : voxels) {
    EXPECT_DOUBLE_EQ(v.size, 0.5);
    EXPECT_NEAR(v.remaining, v.x > 0 ? 0.4 : 0.8, 1e-9);  // (stamp + 5 - 13) / 5
  }
}

// memory (view-aware expiry): a camera at (0, 0, 10) looking down sees x in [-10, 10] m and y in
// [-7.5, 7.5] m of the ground; one at (60, 0, 10) sees none of that.
TemporalOctomapConfig rememberingConfig(double memory) {
  TemporalOctomapConfig config = testConfig();
  config.memory = memory;
  config.memory_confirmation = config.occupancy_threshold;  // one scan confirms (ConfirmationByScans: more)
  return config;
}

void look(TemporalOctomap& octomap, double camera_x, double stamp, const std::vector<point3d>& people = {}) {
  std::vector<point3d> points;
  for (const point3d& person : people) points.push_back(inCamera(person, camera_x, 0, 10));
  octomap.insert(points, nadirCamera(camera_x, 0, 10), stamp, octomap.footprint(vga(), nadirCamera(camera_x, 0, 10)));
}

TEST(ViewAwareExpiry, ANodeInViewNotReobservedExpiresAtItsLifetime) {
  TemporalOctomap octomap(rememberingConfig(120.0));
  look(octomap, 0, 100.0, {point3d(1, 1, 1)});
  look(octomap, 0, 102.0);  // the camera looked again: nobody there
  EXPECT_EQ(octomap.expire(104.9), 0u);
  EXPECT_TRUE(octomap.tree().isNodeOccupied(voxel(octomap, 1, 1, 1)));
  octomap.expire(105.1);
  EXPECT_EQ(voxel(octomap, 1, 1, 1), nullptr);
  EXPECT_EQ(octomap.project().at(1, 1), ProjectedMap::kFree);  // the ground seen at 102 stays free
}

TEST(ViewAwareExpiry, ANodeOutOfViewPersistsUntilMemoryOccupiedAndFreeAlike) {
  TemporalOctomap octomap(rememberingConfig(120.0));
  look(octomap, 0, 100.0, {point3d(1, 1, 1)});
  ASSERT_NE(voxel(octomap, 0.75, 0.75, 5.75), nullptr);  // on the ray to the person
  for (double t = 101; t < 220; t += 1) look(octomap, 60, t);  // the camera elsewhere
  octomap.expire(219.9);
  EXPECT_TRUE(octomap.tree().isNodeOccupied(voxel(octomap, 1, 1, 1)));
  EXPECT_EQ(octomap.project().at(1, 1), ProjectedMap::kOccupied);
  EXPECT_EQ(octomap.project().at(-3, 2), ProjectedMap::kRemembered);  // free ground seen at 100
  EXPECT_EQ(voxel(octomap, 0.75, 0.75, 5.75), nullptr);  // the rays' air, above the band: gone at 105
  octomap.expire(220.1);
  EXPECT_EQ(voxel(octomap, 1, 1, 1), nullptr);
  EXPECT_EQ(octomap.project().at(-3, 2), ProjectedMap::kUnknown);
}

TEST(ViewAwareExpiry, ConfirmationByScansDecidesWhatIsRemembered) {
  TemporalOctomapConfig config = rememberingConfig(120.0);
  config.memory_confirmation = 0.9;  // the default: three scans at hit 0.7 (0.7, 0.845, 0.927)
  TemporalOctomap octomap(config);
  look(octomap, 0, 100.0, {point3d(-3, 2, 1)});
  look(octomap, 0, 100.1, {point3d(-3, 2, 1)});
  // (1, 1, 1) one scan; (4, -2, 0.2) too, in a ground voxel kept by memory (seen free before)
  look(octomap, 0, 100.2, {point3d(1, 1, 1), point3d(-3, 2, 1), point3d(4, -2, 0.2)});
  for (double t = 101; t < 105; t += 1) look(octomap, 60, t);  // the camera elsewhere
  octomap.expire(104.9);
  EXPECT_EQ(octomap.project().at(1, 1), ProjectedMap::kOccupied);   // within one lifetime
  look(octomap, 60, 105.4);
  octomap.expire(105.4);
  EXPECT_EQ(voxel(octomap, 1, 1, 1), nullptr);                        // one scan: forgotten out of view
  EXPECT_EQ(voxel(octomap, 4, -2, 0.2), nullptr);                     // also where free ground was kept
  EXPECT_EQ(octomap.project().at(-3, 2), ProjectedMap::kOccupied);  // three scans: remembered
  for (double t = 106; t < 130; t += 1) look(octomap, 60, t);
  octomap.expire(129.0);
  EXPECT_EQ(octomap.project().at(-3, 2), ProjectedMap::kOccupied);
}

TEST(ViewAwareExpiry, TheRaysAirLivesOneLifetimeAndTheObservedGroundIsRemembered) {
  TemporalOctomap octomap(rememberingConfig(120.0));
  // the ray from the camera at (0, 0, 10) to the end voxel centre (8.25, 0.25, 0.25) crosses z = 1.2 at x = 7.45
  look(octomap, 0, 100.0, {point3d(8, 0, 0.3)});
  ASSERT_NE(voxel(octomap, 7.446, 0.2256, 1.2), nullptr);
  for (double t = 101; t <= 106; t += 1) look(octomap, 60, t);  // the camera elsewhere
  octomap.expire(106.0);
  EXPECT_EQ(voxel(octomap, 7.446, 0.2256, 1.2), nullptr);            // air in the band: one lifetime
  EXPECT_EQ(octomap.project().at(7.4, 0.2), ProjectedMap::kRemembered);  // its ground, seen free: kept
  EXPECT_EQ(octomap.project().at(8.1, 0.1), ProjectedMap::kOccupied);    // the person, out of view
}

TEST(ViewAwareExpiry, ReenteringTheViewWithTheSpotFreeClearsIt) {
  TemporalOctomap octomap(rememberingConfig(120.0));
  look(octomap, 0, 100.0, {point3d(1, 1, 1)});
  look(octomap, 60, 110.0);
  octomap.expire(130.0);
  EXPECT_TRUE(octomap.tree().isNodeOccupied(voxel(octomap, 1, 1, 1)));
  look(octomap, 0, 130.0);  // back over the spot: nobody there any more
  octomap.expire(130.1);
  EXPECT_EQ(voxel(octomap, 1, 1, 1), nullptr);
  EXPECT_EQ(octomap.project().at(1, 1), ProjectedMap::kFree);
}

TEST(ViewAwareExpiry, ThePersonSeenAgainStaysAndTheFootprintDecidesAtTheImageEdge) {
  TemporalOctomap octomap(rememberingConfig(120.0));
  // Ground cell centres at x = 9.75 project to u = 632 (inside the 640 px image), at 10.25 to 648.
  look(octomap, 0, 100.0, {point3d(9.75, 0.25, 1), point3d(10.25, 0.25, 1), point3d(-2, -2, 1)});
  look(octomap, 0, 103.0, {point3d(-2, -2, 1)});
  octomap.expire(106.0);
  EXPECT_EQ(voxel(octomap, 9.75, 0.25, 1), nullptr);  // in view, not seen again
  EXPECT_NE(voxel(octomap, 10.25, 0.25, 1), nullptr);  // out of view: remembered
  EXPECT_NE(voxel(octomap, -2, -2, 1), nullptr);  // seen again
  const std::vector<OccupiedVoxel> voxels = octomap.occupiedVoxels(106.0);
  for (const OccupiedVoxel& v : voxels) EXPECT_EQ(v.remembered, v.x > 10) << v.x;
}

TEST(ViewAwareExpiry, FreeGroundNotObservedWithinTheLifetimeProjectsAsRememberedUntilSeenAgain) {
  TemporalOctomap octomap(rememberingConfig(120.0));
  look(octomap, 0, 100.0);
  octomap.expire(104.9);
  EXPECT_EQ(octomap.project().at(-3, 2), ProjectedMap::kFree);
  look(octomap, 60, 105.0);
  octomap.expire(105.1);  // no change in the column: it turns remembered all the same
  EXPECT_EQ(octomap.project().at(-3, 2), ProjectedMap::kRemembered);
  EXPECT_EQ(octomap.project().at(60, 0), ProjectedMap::kFree);  // seen at 105
  look(octomap, 0, 130.0);
  octomap.expire(130.0);
  EXPECT_EQ(octomap.project().at(-3, 2), ProjectedMap::kFree);
  EXPECT_EQ(octomap.project().at(60, 0), ProjectedMap::kRemembered);
}

TEST(ViewAwareExpiry, MemoryZeroKeepsOutOfViewNodesForTheWholeFlight) {
  TemporalOctomap octomap(rememberingConfig(0.0));
  look(octomap, 0, 100.0, {point3d(1, 1, 1)});
  look(octomap, 60, 101.0);
  octomap.expire(1e6);
  EXPECT_TRUE(octomap.tree().isNodeOccupied(voxel(octomap, 1, 1, 1)));
  EXPECT_EQ(octomap.project().at(-3, 2), ProjectedMap::kRemembered);
}

TEST(ViewAwareExpiry, MemoryEqualToTheLifetimeIgnoresTheView) {
  TemporalOctomap octomap(rememberingConfig(5.0));
  look(octomap, 0, 100.0, {point3d(1, 1, 1)});
  look(octomap, 60, 101.0);
  octomap.expire(104.9);
  EXPECT_EQ(octomap.project().at(-3, 2), ProjectedMap::kFree);  // never remembered
  octomap.expire(105.1);
  EXPECT_EQ(voxel(octomap, 1, 1, 1), nullptr);
  EXPECT_EQ(octomap.project().at(-3, 2), ProjectedMap::kUnknown);
}

TEST(StampProblem, StampsFarAheadOfNowOrFarBehindAreRefusedNamingTheLimit) {
  const double now = 1.7e9;
  EXPECT_EQ(stampProblem(now, now, 1.0, 10.0), "");
  EXPECT_EQ(stampProblem(now + 0.9, now, 1.0, 10.0), "");
  EXPECT_EQ(stampProblem(now - 9.9, now, 1.0, 10.0), "");
  const std::string ahead = stampProblem(2147483658.0, now, 1.0, 10.0);  // 2^31 + 10 s: it crashed tf
  EXPECT_NE(ahead.find("header.stamp 2147483658.000 s is 447483658.000 s ahead of now"), std::string::npos) << ahead;
  EXPECT_NE(ahead.find("more than ~max_stamp_lead = 1.000 s"), std::string::npos) << ahead;
  EXPECT_NE(stampProblem(now + 1e6, now, 1.0, 10.0).find("ahead of now"), std::string::npos);
  const std::string behind = stampProblem(1.0, now, 1.0, 10.0);  // it once wiped the map
  EXPECT_NE(behind.find("s behind now"), std::string::npos) << behind;
  EXPECT_NE(behind.find("more than ~max_stamp_age = 10.000 s"), std::string::npos) << behind;
  EXPECT_NE(stampProblem(std::nan(""), now, 1.0, 10.0).find("not finite"), std::string::npos);
  EXPECT_EQ(stampProblem(0.5, 0.0, 1.0, 10.0), "");  // simulated time just started
}

// base_link level at (0, 0, 10), camera frame in body convention (x forward) looking down:
// base_link -> stereo_cam with q = (x 0, y 0.707, z 0, w 0.707), as in the authors' bags.
octomath::Pose6D bodyConventionCamera() {
  return octomath::Pose6D(octomath::Vector3(0, 0, 10), octomath::Quaternion(M_SQRT1_2, 0, M_SQRT1_2, 0));
}

TEST(TemporalOctomap, CloudsLandingFarOutsideTheHeightBandAreNamed) {
  TemporalOctomap octomap(testConfig());
  const std::vector<point3d> people = {inCamera(point3d(2, 1, 1), 0, 0, 10), inCamera(point3d(-3, 0, 1), 0, 0, 10)};
  EXPECT_EQ(octomap.bandProblem(people, nadirCamera(0, 0, 10)), "");
  // Optical points in a body-convention frame: the depth points forward, the points stay ~10 m up.
  const std::string problem = octomap.bandProblem(people, bodyConventionCamera());
  EXPECT_NE(problem.find("all 2 of its points land at z = "), std::string::npos) << problem;
  EXPECT_NE(problem.find("more than 3 m outside [~occupancy_min_z, ~occupancy_max_z] = [-1, 3] m"), std::string::npos) << problem;
  // One point near the band is enough to insert; NaN and out-of-range points do not count.
  std::vector<point3d> mixed = people;
  mixed.push_back(point3d(0, 0, 1.5));  // lands at z = 10 m
  EXPECT_NE(octomap.bandProblem(mixed, bodyConventionCamera()), "");
  mixed.push_back(point3d(6, 0, 5));  // lands at z = 10 - 6 = 4 m: within 3 m of max_z
  EXPECT_EQ(octomap.bandProblem(mixed, bodyConventionCamera()), "");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(octomap.bandProblem({point3d(nan, 0, 5), point3d(0, 0, 31)}, bodyConventionCamera()), "");
  EXPECT_EQ(octomap.bandProblem({}, bodyConventionCamera()), "");
}

TEST(TemporalOctomapConfig, OutOfRangeValuesNameTheParameter) {
  struct Case {
    void (*breaks)(TemporalOctomapConfig&);
    std::string name;
  };
  const std::vector<Case> cases = {
      {[](TemporalOctomapConfig& c) { c.resolution = 0; }, "~resolution"},
      {[](TemporalOctomapConfig& c) { c.prob_hit = 0.4; }, "~sensor_model/hit"},
      {[](TemporalOctomapConfig& c) { c.prob_miss = 0.6; }, "~sensor_model/miss"},
      {[](TemporalOctomapConfig& c) { c.clamp_min = 0; }, "~sensor_model/min"},
      {[](TemporalOctomapConfig& c) { c.clamp_max = 1; }, "~sensor_model/max"},
      {[](TemporalOctomapConfig& c) { c.occupancy_threshold = 0.99; }, "~occupancy_threshold"},
      {[](TemporalOctomapConfig& c) { c.max_range = -1; }, "~sensor_model/max_range"},
      {[](TemporalOctomapConfig& c) { c.lifetime = std::nan(""); }, "~lifetime"},
      {[](TemporalOctomapConfig& c) { c.memory = 3.0; }, "~memory"},
      {[](TemporalOctomapConfig& c) { c.memory = INFINITY; }, "~memory"},
      {[](TemporalOctomapConfig& c) { c.ground_z = INFINITY; }, "~ground_z"},
      {[](TemporalOctomapConfig& c) { c.max_z = c.min_z; }, "~occupancy_max_z"},
  };
  for (const Case& broken : cases) {
    TemporalOctomapConfig config = testConfig();
    broken.breaks(config);
    try {
      TemporalOctomap octomap(config);
      ADD_FAILURE() << broken.name << " accepted";
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("parameter " + broken.name + " = "), std::string::npos) << error.what();
    }
  }
  EXPECT_NO_THROW(TemporalOctomap octomap(testConfig()));
}

}  // namespace
}  // namespace safety_pipeline

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
