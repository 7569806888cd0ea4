# People converging on the take-over point (30, 10) from outside the camera's view there. The survey
# flies along y = 10 m from x = 8 to 52 m and back to (30, 10), over them all. `runner` walks west
# from x = 70 m; from the approach on the mission monitor sets its speed (run_scenarios: converging,
# paced_walker) so that it reaches (30, 10) as the vehicle touches down: faster than the sinking
# camera's view shrinks, so the camera does not see it during the descent. Three more stand where
# the survey sees them and start walking (start_time) towards points 3.5-4 m around the take-over
# point, where they stop and watch; they enter the view during the descent.
# Format: README, section sim_world -> Scenario files.
ground:
  seed: 30
people:
  - {name: bystander_0, position: [36.0, 19.0]}
  - {name: bystander_1, position: [23.0, 1.0]}
walkers:
  - {name: runner, position: [70.0, 10.0], waypoints: [[30.0, 10.0]], cyclic: false, velocity: 0.6}
  - {name: west_0, position: [6.0, 6.0], waypoints: [[26.5, 8.5]], cyclic: false, velocity: 1.1, start_time: 24.0}
  - {name: west_1, position: [5.0, 14.0], waypoints: [[26.3, 12.0]], cyclic: false, velocity: 1.2, start_time: 26.0}
  - {name: north_0, position: [22.0, 20.0], waypoints: [[28.0, 13.5]], cyclic: false, velocity: 0.7, start_time: 34.0}
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    waypoints: [[8.0, 10.0], [52.0, 10.0], [30.0, 10.0]]
  survey_speed: 3.0
  survey_duration: 0.0
  engage_time: 22.0
  engage: service
