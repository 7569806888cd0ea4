# A small self-contained crowd (no Gazebo world needed): 8 standing people, 4 walkers (two of
# them walking as a group). Format: docs/simulator.md, Scenario files.
ground:
  seed: 11
people:
  - {name: standing_0, position: [4.0, 2.0], yaw: 0.3}
  - {name: standing_1, position: [5.2, 2.6], yaw: 2.0}
  - {name: standing_2, position: [4.4, 3.4], yaw: -1.2}
  - {name: standing_3, position: [-3.0, 4.0], yaw: 1.0}
  - {name: standing_4, position: [-2.2, 5.1], yaw: 3.0}
  - {name: standing_5, position: [-6.0, -3.0], yaw: 0.0}
  - {name: standing_6, position: [1.0, -5.0], yaw: -2.5}
  - {name: standing_7, position: [7.0, -4.0], yaw: 1.7}
walkers:
  - name: walker_0
    position: [-8.0, 0.0]
    waypoints: [[8.0, 0.0], [-8.0, 0.0]]
  - name: walker_1
    position: [0.0, 8.0]
    waypoints: [[0.0, -8.0], [0.0, 8.0]]
    velocity: 1.1
  - name: pair_0
    position: [-6.0, -7.0]
    waypoints: [[6.0, -7.0], [6.0, 7.0], [-6.0, 7.0], [-6.0, -7.0]]
    group: pair
  - name: pair_1
    position: [-6.0, -6.0]
    waypoints: [[6.0, -7.0], [6.0, 7.0], [-6.0, 7.0], [-6.0, -7.0]]
    group: pair
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    lawnmower: {origin: [-8.0, -8.0], size: [16.0, 16.0], spacing: 8.0}
  survey_speed: 2.0
  survey_duration: 40.0
  engage_time: 45.0
  engage: service
