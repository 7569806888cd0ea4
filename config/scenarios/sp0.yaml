# The authors' SP0 world: 56 standing people (Gazebo models Nurse*) read from the shared data
# beside the checkout. Mission as in their runs: take-off to ~10 m, survey over the crowd,
# then the landing commander. Format: docs/simulator.md, Scenario files.
sdf: ../../../shared/data/worlds/baylands_bench_SP0.world
ground:
  seed: 0
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    waypoints: [[10.0, 30.0], [40.0, 30.0], [65.0, 45.0], [40.0, 60.0], [15.0, 50.0]]
  survey_speed: 3.0
  survey_duration: 80.0
  engage_time: 90.0
  engage: service
