# The authors' SP2 world: 15 standing people and 5 social-force walkers (Gazebo actors with
# libPedestrianSFMPlugin), read from the shared data beside the checkout.
# Format: docs/simulator.md, Scenario files.
sdf: ../../../shared/data/worlds/baylands_bench_SP2.world
ground:
  seed: 2
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    lawnmower: {origin: [20.0, 40.0], size: [40.0, 30.0], spacing: 10.0}
  survey_speed: 3.0
  survey_duration: 80.0
  engage_time: 90.0
  engage: service
