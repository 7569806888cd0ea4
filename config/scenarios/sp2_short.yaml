# The authors' SP2 world (shared data) with a short survey: a few seconds over the crowd before
# the commander takes over (few observations); also the demo mission (make demo).
# Format: docs/simulator.md, Scenario files.
sdf: ../../../shared/data/worlds/baylands_bench_SP2.world
ground:
  seed: 2
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    waypoints: [[28.0, 42.0], [36.0, 48.0]]
  survey_speed: 5.0
  survey_duration: 8.0
  engage_time: 10.0
  engage: service
