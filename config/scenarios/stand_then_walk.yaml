# A person who stands still, then walks onto the landing spot: as intruder_late.yaml the vehicle
# takes over above a group of three standing people and its target lies a few metres aside, west of
# it; the walker `waiter` stands about 10 m north-east of those targets, in the camera's view through
# the 12 s of the hover, until the mission monitor sends it onto the commander's active target as
# the approach begins, at the speed that brings it there at touchdown (run_scenarios:
# stand_then_walk, intrude_on: APPROACH, intrude_timing: touchdown; about 0.65 m/s). It starts
# walking in view; the sinking camera's view shrinks faster than it walks, so it leaves the view
# halfway down and enters the safety radius in the descent's last seconds, unseen.
# Format: docs/simulator.md, Scenario files.
ground:
  seed: 16
people:
  - {name: group_0, position: [10.0, 10.0]}
  - {name: group_1, position: [11.0, 10.6]}
  - {name: group_2, position: [10.4, 9.0]}
  - {name: bystander, position: [15.0, 2.0]}
walkers:
  - name: waiter
    position: [13.5, 17.5]
    waypoints: [[13.5, 17.5]]
    cyclic: false
    velocity: 1.0
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    waypoints: [[10.0, 10.0]]
  survey_speed: 3.0
  survey_duration: 0.0
  engage_time: 12.0
  engage: service
