# A footpath: the vehicle takes over above (14, 10), free ground all around, so it lands about
# where it is. A pedestrian walks west along y = 10 m from x = 76 m towards that spot; the survey
# flies over it (x = 50 m) before the vehicle turns back. From the approach on, the mission monitor
# sets its speed (run_scenarios: footpath, paced_walker) so that it reaches (14, 10) as the vehicle
# touches down, whichever target the commander lands on: 0.8-1.2 m/s, faster than the sinking
# camera's view shrinks (0.7 m/s x 1.09), so the camera does not see it during the descent. The
# paper's commander cannot know it is coming; one that tracked it during the survey can.
# Format: docs/simulator.md, Scenario files.
ground:
  seed: 12
people:
  - {name: bystander_0, position: [6.0, 18.0]}
  - {name: bystander_1, position: [7.0, 18.5]}
  - {name: bystander_2, position: [24.0, 2.0]}
walkers:
  - name: pedestrian
    position: [76.0, 10.0]
    waypoints: [[14.0, 10.0]]
    cyclic: false
    velocity: 1.2
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    waypoints: [[50.0, 10.0], [14.0, 10.0]]
  survey_speed: 3.0
  survey_duration: 0.0
  engage_time: 14.0
  engage: service
