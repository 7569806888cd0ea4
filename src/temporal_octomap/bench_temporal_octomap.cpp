// bench_temporal_octomap: the figures of scripts/bench_octomap (run through it; docs/nodes/temporal_octomap.md).
//  1. survey: a 640x480 camera (hfov 1.65 rad, as the simulator's) at 10 m flies a lawnmower over
//     200 m x 200 m at 0.5 m; each frame inserts 100 people points and its ground footprint,
//     expires and projects. Lifetime 5 s, memory 0 (what left the view is kept for the whole flight),
//     so the map fills the whole area. Median ms per frame; leaf count against the area's columns.
//  2. soak: 10 simulated minutes at 10 Hz, lifetime 5 s, a steady crowd of 50 people walking
//     (1.2 m/s, 2 points each) under a hovering camera (0.3 m position jitter); leaf count at the
//     end over the count after the first lifetime (a leak would keep every trail: several x).
//  3. one cloud of 10^5 points (people heights, spread over the footprint): ms per insertion.
// With --json the last line is one JSON object.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "safety_pipeline/temporal_octomap.h"

using safety_pipeline::CameraModel;
using safety_pipeline::TemporalOctomap;
using safety_pipeline::TemporalOctomapConfig;
using octomap::point3d;

namespace {

constexpr double kHeight = 10.0, kRate = 10.0;

CameraModel simulatorCamera() {
  CameraModel camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = (camera.width / 2.0) / std::tan(1.65 / 2.0);
  camera.cx = (camera.width - 1) / 2.0;
  camera.cy = (camera.height - 1) / 2.0;
  return camera;
}

// Downward optical frame at (x, y, kHeight): x right = map +x, y down = map -y, z = map -z.
octomath::Pose6D nadir(double x, double y) {
  return octomath::Pose6D(octomath::Vector3(x, y, kHeight), octomath::Quaternion(0, 1, 0, 0));
}

point3d toCamera(const point3d& p, double x, double y) { return point3d(p.x() - x, -(p.y() - y), kHeight - p.z()); }

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values.empty() ? 0.0 : values[values.size() / 2];
}

struct Frame {
  double footprint_ms, insert_ms, expire_ms, project_ms, total_ms;
};

Frame step(TemporalOctomap& octomap, const CameraModel& camera, const std::vector<point3d>& points, double x,
           double y, double stamp) {
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  const octomath::Pose6D pose = nadir(x, y);
  const auto t0 = Clock::now();
  const octomap::KeySet ground = octomap.footprint(camera, pose);
  const auto t1 = Clock::now();
  octomap.insert(points, pose, stamp, ground);
  const auto t2 = Clock::now();
  octomap.expire(stamp);
  const auto t3 = Clock::now();
  octomap.project();
  const auto t4 = Clock::now();
  return {ms(t0, t1), ms(t1, t2), ms(t2, t3), ms(t3, t4), ms(t0, t4)};
}

}  // namespace

int main(int argc, char** argv) {
  const bool json = argc > 1 && std::strcmp(argv[1], "--json") == 0;
  const CameraModel camera = simulatorCamera();
  std::mt19937 random(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  // 1. survey
  TemporalOctomapConfig config;
  config.resolution = 0.5;
  config.lifetime = 5.0;
  config.memory = 0.0;
  TemporalOctomap survey(config);
  const double half_x = kHeight * camera.width / 2 / camera.fx, half_y = kHeight * camera.height / 2 / camera.fy;
  const double lane_spacing = 1.8 * half_y;  // 10 % overlap between lanes
  std::vector<Frame> frames;
  double stamp = 0.0;
  int lane = 0;
  for (double lane_y = -100 + half_y; lane_y <= 100 - half_y + 1e-9; lane_y += lane_spacing, ++lane) {
    const bool forward = lane % 2 == 0;
    for (double s = -100 + half_x; s <= 100 - half_x; s += 1.0) {  // 10 m/s at 10 Hz
      const double x = forward ? s : -s;
      std::vector<point3d> points;
      for (int i = 0; i < 100; ++i) {
        const point3d person(x + (2 * unit(random) - 1) * half_x, lane_y + (2 * unit(random) - 1) * half_y,
                             1.8 * unit(random));
        points.push_back(toCamera(person, x, lane_y));
      }
      frames.push_back(step(survey, camera, points, x, lane_y, stamp));
      stamp += 1.0 / kRate;
    }
  }
  auto column = [&frames](double Frame::*field) {
    std::vector<double> values;
    for (const Frame& f : frames) values.push_back(f.*field);
    return median(values);
  };
  const double survey_median = column(&Frame::total_ms);
  const auto& survey_map = survey.project();
  const double survey_columns = 200.0 * 200.0 / (config.resolution * config.resolution);
  std::printf("survey: %zu frames, 100 points + footprint each, lifetime %.0f s, memory %.0f (the whole flight), map "
              "%u x %u cells (%.0f x %.0f m) at %.2f m, %u leaves = %.2f x the area's %.0f columns\n",
              frames.size(), config.lifetime, config.memory, survey_map.width, survey_map.height,
              survey_map.width * config.resolution, survey_map.height * config.resolution, config.resolution,
              survey.leafCount(), survey.leafCount() / survey_columns, survey_columns);
  std::printf("  median ms per frame: total %.3f = footprint %.3f + insert %.3f + expire %.3f + project %.3f\n",
              survey_median, column(&Frame::footprint_ms), column(&Frame::insert_ms), column(&Frame::expire_ms),
              column(&Frame::project_ms));

  // 2. soak
  TemporalOctomap soak(config);
  struct Walker {
    double x, y, heading;
  };
  // Walkers stay in view: inside 80 % of the footprint, turning back at its edges.
  const double room_x = 0.8 * half_x, room_y = 0.8 * half_y;
  std::vector<Walker> crowd(50);
  for (Walker& w : crowd) {
    w = {room_x * (2 * unit(random) - 1), room_y * (2 * unit(random) - 1), 2 * M_PI * unit(random)};
  }
  const int soak_frames = static_cast<int>(600 * kRate);
  unsigned after_first_lifetime = 0, peak = 0;
  std::vector<double> soak_ms;
  for (int frame = 0; frame < soak_frames; ++frame) {
    const double t = frame / kRate, x = 0.3 * (2 * unit(random) - 1), y = 0.3 * (2 * unit(random) - 1);
    std::vector<point3d> points;
    for (Walker& w : crowd) {
      w.heading += 0.3 * (2 * unit(random) - 1);
      w.x += 0.12 * std::cos(w.heading);  // 1.2 m/s
      w.y += 0.12 * std::sin(w.heading);
      if (std::abs(w.x) > room_x) w.heading = M_PI - w.heading, w.x = std::clamp(w.x, -room_x, room_x);
      if (std::abs(w.y) > room_y) w.heading = -w.heading, w.y = std::clamp(w.y, -room_y, room_y);
      for (const double z : {1.0, 1.6}) {
        const point3d person(w.x + 0.1 * (2 * unit(random) - 1), w.y + 0.1 * (2 * unit(random) - 1), z);
        points.push_back(toCamera(person, x, y));
      }
    }
    soak_ms.push_back(step(soak, camera, points, x, y, t).total_ms);
    if (frame + 1 == static_cast<int>(config.lifetime * kRate)) after_first_lifetime = soak.leafCount();
    peak = std::max(peak, soak.leafCount());
  }
  const double growth = static_cast<double>(soak.leafCount()) / after_first_lifetime;
  std::printf("soak: %d frames (%.0f simulated s), lifetime %.0f s: %u leaves after the first lifetime, %u at the end "
              "(peak %u): ratio %.3f; median %.3f ms per frame; map %u x %u\n",
              soak_frames, soak_frames / kRate, config.lifetime, after_first_lifetime, soak.leafCount(), peak, growth,
              median(soak_ms), soak.project().width, soak.project().height);

  // 3. a cloud of 10^5 points
  std::vector<double> big_ms;
  TemporalOctomap big(config);
  for (int repeat = 0; repeat < 5; ++repeat) {
    std::vector<point3d> points;
    for (int i = 0; i < 100000; ++i) {
      const point3d p((2 * unit(random) - 1) * half_x, (2 * unit(random) - 1) * half_y, 1.8 * unit(random));
      points.push_back(toCamera(p, 0, 0));
    }
    big_ms.push_back(step(big, camera, points, 0, 0, repeat / kRate).total_ms);
  }
  std::printf("10^5 points: median %.1f ms per insertion (footprint + insert + expire + project), %u leaves\n",
              median(big_ms), big.leafCount());

  if (json) {
    std::printf(
        "{\"insert_project_ms_median\": %.4f, \"node_growth_ratio_soak\": %.4f, \"cloud_1e5_points_ms\": %.3f, "
        "\"survey_frames\": %zu, \"survey_map_cells\": [%u, %u], \"survey_leaves\": %u, \"survey_columns\": %.0f, "
        "\"soak_leaves_after_first_lifetime\": %u, \"soak_leaves_end\": %u, \"soak_ms_median\": %.4f}\n",
        survey_median, growth, median(big_ms), frames.size(), survey_map.width, survey_map.height, survey.leafCount(),
        survey_columns, after_first_lifetime, soak.leafCount(), median(soak_ms));
  }
  return 0;
}
