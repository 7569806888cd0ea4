# A footpath: a wall of 11 standing people along x = 10 m (y = 0-20 m, 2 m apart; a queue, a
# barrier) and the vehicle taking over just east of it, above (11, 10), so its nearest free point
# lies east of the wall at about (12.75, 10). A pedestrian walks west along y = 10 m from x = 70 m
# towards that point; the survey flies over it (x = 42 m) before the vehicle turns back to the
# wall. From the approach on, the mission monitor sets its speed (run_scenarios: footpath,
# paced_walker) so that it reaches (12.75, 10) as the vehicle touches down, whichever target the
# commander lands on: about 1 m/s, faster than the sinking camera's view shrinks (0.7 m/s x 1.09),
# so the camera never sees it during the descent. The paper's commander cannot know it is coming;
# one that tracks it from the survey can.
# Format: README, section sim_world -> Scenario files.
ground:
  seed: 12
people:
  - {name: wall_0, position: [10.0, 0.0]}
  - {name: wall_1, position: [10.0, 2.0]}
  - {name: wall_2, position: [10.0, 4.0]}
  - {name: wall_3, position: [10.0, 6.0]}
  - {name: wall_4, position: [10.0, 8.0]}
  - {name: wall_5, position: [10.0, 10.0]}
  - {name: wall_6, position: [10.0, 12.0]}
  - {name: wall_7, position: [10.0, 14.0]}
  - {name: wall_8, position: [10.0, 16.0]}
  - {name: wall_9, position: [10.0, 18.0]}
  - {name: wall_10, position: [10.0, 20.0]}
walkers:
  - name: pedestrian
    position: [70.0, 10.0]
    waypoints: [[12.75, 10.0]]
    cyclic: false
    velocity: 1.2
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    waypoints: [[42.0, 10.0], [11.0, 10.0]]
  survey_speed: 3.0
  survey_duration: 0.0
  engage_time: 14.0
  engage: service
