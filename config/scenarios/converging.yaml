# People converging on the take-over point (30, 10) from outside the camera's view there. The survey
# flies along y = 10 m from x = 8 to 60 m and back to (30, 10). `runner` walks west along y = 10 m
# from x = 100 m at 1.2 m/s; the survey's turn at x = 60 m sees it for a few seconds. From the
# approach on the mission monitor sets its speed (run_scenarios: converging, paced_walker) so that it
# reaches (30, 10) as the vehicle touches down (about its own speed, 19 m in some 15 s): faster than
# the sinking camera's view shrinks, so the camera does not see it during the descent. Three more
# stand beside the survey's line (west_0 and west_1 in its view, north_0 just outside it) and start
# walking (start_time) towards points 3.5-4 m around the take-over point, where they stop and watch.
# Format: docs/simulator.md, Scenario files.
ground:
  seed: 30
people:
  - {name: bystander_0, position: [36.0, 19.0]}
  - {name: bystander_1, position: [23.0, 1.0]}
walkers:
  - {name: runner, position: [100.0, 10.0], waypoints: [[30.0, 10.0]], cyclic: false, velocity: 1.2}
  - {name: west_0, position: [6.0, 6.0], waypoints: [[26.5, 8.5]], cyclic: false, velocity: 1.1, start_time: 30.0}
  - {name: west_1, position: [5.0, 14.0], waypoints: [[26.3, 12.0]], cyclic: false, velocity: 1.2, start_time: 32.0}
  - {name: north_0, position: [22.0, 20.0], waypoints: [[28.0, 13.5]], cyclic: false, velocity: 0.7, start_time: 40.0}
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    waypoints: [[8.0, 10.0], [60.0, 10.0], [30.0, 10.0]]
  survey_speed: 3.0
  survey_duration: 0.0
  engage_time: 28.0
  engage: service
