# No people at all: the commander lands at the first safe spot it sees.
# Format: docs/simulator.md, Scenario files.
ground:
  seed: 4
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    waypoints: [[10.0, 10.0]]
  survey_speed: 3.0
  survey_duration: 0.0
  engage_time: 10.0
  engage: service
