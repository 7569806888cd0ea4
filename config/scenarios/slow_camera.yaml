# The short survey of the SP2 world (sp2_short.yaml) with the camera at 0.6 Hz: the map's newest
# observation gets up to 1.7 s old (plus the detector's time), beyond the 1.33 s on which the
# touchdown may be made, so the commander pauses the last part of the descent until the next cloud.
# Format: docs/simulator.md, scenario files.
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
camera:
  camera_rate: 0.6
