# A late intruder: as intruder.yaml, the vehicle takes over above a group of three standing people
# and its target lies a few metres aside, west of it; the walker `stroller` stands 10 m west of those targets until the
# mission monitor sends it onto the commander's active target when the descent begins, at the speed
# that brings it there as the vehicle touches down (run_scenarios: intruder_late,
# intrude_timing:=touchdown; 0.3-0.7 m/s here). It enters the safety radius in the last seconds of
# the descent, below 3 m, when the sinking camera no longer sees the whole radius.
# Format: docs/simulator.md, Scenario files.
ground:
  seed: 6
people:
  - {name: group_0, position: [10.0, 10.0]}
  - {name: group_1, position: [11.0, 10.6]}
  - {name: group_2, position: [10.4, 9.0]}
  - {name: bystander, position: [4.0, 14.0]}
walkers:
  - name: stroller
    position: [-3.5, 9.0]
    waypoints: [[-3.5, 9.0]]
    cyclic: false
    velocity: 0.6
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    waypoints: [[10.0, 10.0]]
  survey_speed: 3.0
  survey_duration: 0.0
  engage_time: 12.0
  engage: service
