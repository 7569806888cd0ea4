# An intruder: the vehicle takes over above a group of three standing people, so its target lies
# a few metres aside; the walker `intruder` stands still (its only waypoint is where it stands)
# until the mission monitor sends it onto the commander's active target (run_scenarios:
# intruder_approach / intruder_descent; reaction_s measured there).
# Format: docs/simulator.md, Scenario files.
ground:
  seed: 6
people:
  - {name: group_0, position: [10.0, 10.0]}
  - {name: group_1, position: [11.0, 10.6]}
  - {name: group_2, position: [10.4, 9.0]}
  - {name: bystander, position: [4.0, 14.0]}
walkers:
  - name: intruder
    position: [16.0, 13.0]
    waypoints: [[16.0, 13.0]]
    cyclic: false
    velocity: 1.6
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    waypoints: [[10.0, 10.0]]
  survey_speed: 3.0
  survey_duration: 0.0
  engage_time: 12.0
  engage: service
