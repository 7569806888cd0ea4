# A crossing stream: 20 walkers (numpy default_rng(8)) going back and forth along x between x = 2
# and 38 m at 1.25-1.75 m/s in a band y = 12-28 m, the vehicle taking over above its middle; the
# ground on either side of the band is free but for a few standing people. The paper's failed
# experiment (#6) blamed people moving; here the nearest free cells are gaps of the stream.
# Format: docs/simulator.md, Scenario files.
ground:
  seed: 8
people:
  - {name: standing_0, position: [20.0, 7.0]}
  - {name: standing_1, position: [21.0, 7.5]}
  - {name: standing_2, position: [19.0, 33.0]}
  - {name: standing_3, position: [8.0, 31.0]}
  - {name: standing_4, position: [32.0, 6.0]}
walkers:
  - {name: walker_0, position: [37.5, 17.2], waypoints: [[38.0, 17.2], [2.0, 17.2]], velocity: 1.39}
  - {name: walker_1, position: [33.3, 24.6], waypoints: [[2.0, 24.6], [38.0, 24.6]], velocity: 1.43}
  - {name: walker_2, position: [15.4, 19.0], waypoints: [[38.0, 19.0], [2.0, 19.0]], velocity: 1.26}
  - {name: walker_3, position: [10.7, 19.7], waypoints: [[2.0, 19.7], [38.0, 19.7]], velocity: 1.35}
  - {name: walker_4, position: [9.0, 15.0], waypoints: [[38.0, 15.0], [2.0, 15.0]], velocity: 1.69}
  - {name: walker_5, position: [11.2, 18.8], waypoints: [[2.0, 18.8], [38.0, 18.8]], velocity: 1.55}
  - {name: walker_6, position: [25.3, 21.7], waypoints: [[38.0, 21.7], [2.0, 21.7]], velocity: 1.75}
  - {name: walker_7, position: [15.4, 14.4], waypoints: [[2.0, 14.4], [38.0, 14.4]], velocity: 1.37}
  - {name: walker_8, position: [8.5, 12.3], waypoints: [[38.0, 12.3], [2.0, 12.3]], velocity: 1.44}
  - {name: walker_9, position: [24.2, 18.3], waypoints: [[2.0, 18.3], [38.0, 18.3]], velocity: 1.47}
  - {name: walker_10, position: [10.0, 21.7], waypoints: [[38.0, 21.7], [2.0, 21.7]], velocity: 1.28}
  - {name: walker_11, position: [5.5, 17.3], waypoints: [[2.0, 17.3], [38.0, 17.3]], velocity: 1.42}
  - {name: walker_12, position: [27.9, 19.4], waypoints: [[38.0, 19.4], [2.0, 19.4]], velocity: 1.72}
  - {name: walker_13, position: [36.4, 12.8], waypoints: [[2.0, 12.8], [38.0, 12.8]], velocity: 1.63}
  - {name: walker_14, position: [6.3, 27.8], waypoints: [[38.0, 27.8], [2.0, 27.8]], velocity: 1.43}
  - {name: walker_15, position: [28.9, 20.0], waypoints: [[2.0, 20.0], [38.0, 20.0]], velocity: 1.39}
  - {name: walker_16, position: [11.9, 19.2], waypoints: [[38.0, 19.2], [2.0, 19.2]], velocity: 1.47}
  - {name: walker_17, position: [22.3, 20.2], waypoints: [[2.0, 20.2], [38.0, 20.2]], velocity: 1.62}
  - {name: walker_18, position: [24.7, 15.9], waypoints: [[38.0, 15.9], [2.0, 15.9]], velocity: 1.25}
  - {name: walker_19, position: [18.5, 21.8], waypoints: [[2.0, 21.8], [38.0, 21.8]], velocity: 1.28}
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    waypoints: [[6.0, 10.0], [34.0, 10.0], [34.0, 30.0], [6.0, 30.0], [20.0, 20.0]]
  survey_speed: 3.0
  survey_duration: 0.0
  engage_time: 34.0
  engage: service
