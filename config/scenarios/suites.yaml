# Scenarios of run_scenarios and make demo (docs/simulator.md). Per scenario: file (relative to
# this folder), expect (land: success = landed >= the safety radius from everyone; hold: success =
# never landed before max_duration), max_duration (s of sim time), args (extra mission.launch args).
scenarios:
  sp0: {file: sp0.yaml, max_duration: 220}
  sp1_dense: {file: sp1_dense.yaml, max_duration: 220}
  sp2: {file: sp2.yaml, max_duration: 220}
  dense_walkers: {file: dense_walkers.yaml, max_duration: 150}
  crossing_crowd: {file: crossing_crowd.yaml, max_duration: 150}
  dense_stream: {file: dense_stream.yaml, max_duration: 240}
  short_survey: {file: sp2_short.yaml, max_duration: 120}
  intruder_approach: {file: intruder.yaml, max_duration: 100, args: {intruder: intruder, intrude_on: APPROACH}}
  intruder_descent: {file: intruder.yaml, max_duration: 100, args: {intruder: intruder, intrude_on: DESCEND}}
  # A walker sent onto the target as the descent begins, timed to arrive at touchdown.
  intruder_late: {file: intruder_late.yaml, max_duration: 100,
                  args: {intruder: stroller, intrude_on: DESCEND, intrude_timing: touchdown}}
  # A pedestrian on a footpath to the spot, paced to reach it at touchdown, unseen during the descent.
  footpath: {file: footpath.yaml, max_duration: 120, args: {paced_walker: pedestrian, paced_goal: "[14.0, 10.0]"}}
  # Joggers at 2.2-3.0 m/s crossing the area in every direction.
  joggers: {file: joggers.yaml, max_duration: 120}
  # 40 people wandering between random waypoints, alone and in groups.
  busy_plaza: {file: busy_plaza.yaml, max_duration: 120}
  # People converging on the take-over point from outside the camera's view there; one paced to
  # reach it at touchdown.
  converging: {file: converging.yaml, max_duration: 120, args: {paced_walker: runner, paced_goal: "[30.0, 10.0]"}}
  # A person seen standing still, then walking onto the target as the approach begins, timed to
  # arrive at touchdown.
  stand_then_walk: {file: stand_then_walk.yaml, max_duration: 100,
                    args: {intruder: waiter, intrude_on: APPROACH, intrude_timing: touchdown}}
  # 120 s: under two missions on two cores a landing took 68 s of sim time (40 s unloaded).
  no_people: {file: no_people.yaml, max_duration: 120}
  no_safe_spot: {file: no_safe_spot.yaml, expect: hold, max_duration: 60}
  # Faults: the map stops arriving during the descent -> abort, never land on a stale map.
  fault_map_stops: {file: no_people.yaml, expect: hold, max_duration: 60, args: {fault: stop_map}}
  # The bridge's link cut for 3 s during the approach (its process stopped): the vehicle loiters, the
  # commander resumes and lands.
  fault_link_cut: {file: intruder.yaml, max_duration: 90, args: {fault: freeze_bridge}}
  # The point cloud generator killed when the commander engages: roslaunch respawns it; the commander flies
  # on what the map still holds (cells it stops seeing expire to unknown) and lands once clouds return.
  fault_detector_killed: {file: sp2_short.yaml, max_duration: 120, args: {fault: kill_detector}}
  # Perception slower than the descent: clouds at 0.6 Hz; the commander pauses the last part of the
  # descent on every map older than safety_radius / walking_speed, resumes on the next, and lands.
  fault_slow_camera: {file: slow_camera.yaml, max_duration: 180}
suites:
  demo: [short_survey]
  paper: [sp0, sp1_dense, sp2]
  all: [sp0, sp1_dense, sp2, dense_walkers, short_survey, intruder_approach, intruder_descent, no_people,
        no_safe_spot]
  # Walking crowds and intruders: the paper's commander against prediction (run_scenarios --suite walkers
  # --compare paper).
  walkers: [dense_walkers, crossing_crowd, dense_stream, intruder_approach, intruder_descent, intruder_late,
            footpath, joggers, busy_plaza, converging, stand_then_walk]
  faults: [fault_map_stops, fault_link_cut, fault_detector_killed, fault_slow_camera, no_people]
