# A dense crossing stream: 36 walkers (drawn once with numpy default_rng(11): y uniform in 13-27 m, x in
# 2.5-37.5 m, speed 1.3-1.8 m/s, half each way) going back and forth along x between x = 2 and
# 38 m, a 14 m band about twice as dense as crossing_crowd's, the vehicle taking over above its
# middle; the ground on either side is free but for five standing people. Gaps in the stream are
# the nearest free cells, and they close as people walk on.
# Format: docs/simulator.md, Scenario files.
ground:
  seed: 11
people:
  - {name: standing_0, position: [20.0, 7.0]}
  - {name: standing_1, position: [21.0, 7.5]}
  - {name: standing_2, position: [19.0, 33.0]}
  - {name: standing_3, position: [8.0, 31.0]}
  - {name: standing_4, position: [32.0, 6.0]}
walkers:
  - {name: walker_0, position: [20.0, 14.8], waypoints: [[38.0, 14.8], [2.0, 14.8]], velocity: 1.60}
  - {name: walker_1, position: [35.0, 15.1], waypoints: [[38.0, 15.1], [2.0, 15.1]], velocity: 1.34}
  - {name: walker_2, position: [24.3, 26.3], waypoints: [[2.0, 26.3], [38.0, 26.3]], velocity: 1.48}
  - {name: walker_3, position: [12.1, 22.3], waypoints: [[2.0, 22.3], [38.0, 22.3]], velocity: 1.37}
  - {name: walker_4, position: [20.4, 22.4], waypoints: [[2.0, 22.4], [38.0, 22.4]], velocity: 1.71}
  - {name: walker_5, position: [9.7, 26.7], waypoints: [[38.0, 26.7], [2.0, 26.7]], velocity: 1.58}
  - {name: walker_6, position: [23.2, 17.9], waypoints: [[2.0, 17.9], [38.0, 17.9]], velocity: 1.42}
  - {name: walker_7, position: [7.0, 25.1], waypoints: [[38.0, 25.1], [2.0, 25.1]], velocity: 1.53}
  - {name: walker_8, position: [33.9, 14.2], waypoints: [[38.0, 14.2], [2.0, 14.2]], velocity: 1.51}
  - {name: walker_9, position: [9.6, 22.4], waypoints: [[38.0, 22.4], [2.0, 22.4]], velocity: 1.75}
  - {name: walker_10, position: [9.5, 13.5], waypoints: [[38.0, 13.5], [2.0, 13.5]], velocity: 1.47}
  - {name: walker_11, position: [26.9, 25.7], waypoints: [[38.0, 25.7], [2.0, 25.7]], velocity: 1.47}
  - {name: walker_12, position: [37.4, 15.2], waypoints: [[2.0, 15.2], [38.0, 15.2]], velocity: 1.53}
  - {name: walker_13, position: [3.7, 13.8], waypoints: [[2.0, 13.8], [38.0, 13.8]], velocity: 1.72}
  - {name: walker_14, position: [13.6, 17.3], waypoints: [[38.0, 17.3], [2.0, 17.3]], velocity: 1.34}
  - {name: walker_15, position: [31.9, 13.3], waypoints: [[38.0, 13.3], [2.0, 13.3]], velocity: 1.53}
  - {name: walker_16, position: [9.3, 23.3], waypoints: [[2.0, 23.3], [38.0, 23.3]], velocity: 1.33}
  - {name: walker_17, position: [3.4, 25.5], waypoints: [[38.0, 25.5], [2.0, 25.5]], velocity: 1.70}
  - {name: walker_18, position: [3.1, 14.3], waypoints: [[2.0, 14.3], [38.0, 14.3]], velocity: 1.45}
  - {name: walker_19, position: [32.4, 19.9], waypoints: [[38.0, 19.9], [2.0, 19.9]], velocity: 1.41}
  - {name: walker_20, position: [36.7, 16.6], waypoints: [[38.0, 16.6], [2.0, 16.6]], velocity: 1.77}
  - {name: walker_21, position: [13.5, 19.1], waypoints: [[38.0, 19.1], [2.0, 19.1]], velocity: 1.67}
  - {name: walker_22, position: [16.6, 13.9], waypoints: [[2.0, 13.9], [38.0, 13.9]], velocity: 1.42}
  - {name: walker_23, position: [21.6, 23.4], waypoints: [[2.0, 23.4], [38.0, 23.4]], velocity: 1.63}
  - {name: walker_24, position: [35.0, 23.9], waypoints: [[2.0, 23.9], [38.0, 23.9]], velocity: 1.37}
  - {name: walker_25, position: [18.0, 15.0], waypoints: [[2.0, 15.0], [38.0, 15.0]], velocity: 1.69}
  - {name: walker_26, position: [3.7, 23.6], waypoints: [[38.0, 23.6], [2.0, 23.6]], velocity: 1.48}
  - {name: walker_27, position: [7.5, 27.0], waypoints: [[38.0, 27.0], [2.0, 27.0]], velocity: 1.42}
  - {name: walker_28, position: [33.0, 13.9], waypoints: [[38.0, 13.9], [2.0, 13.9]], velocity: 1.62}
  - {name: walker_29, position: [5.3, 20.0], waypoints: [[38.0, 20.0], [2.0, 20.0]], velocity: 1.61}
  - {name: walker_30, position: [6.5, 13.5], waypoints: [[2.0, 13.5], [38.0, 13.5]], velocity: 1.58}
  - {name: walker_31, position: [25.0, 17.5], waypoints: [[38.0, 17.5], [2.0, 17.5]], velocity: 1.48}
  - {name: walker_32, position: [16.3, 17.4], waypoints: [[38.0, 17.4], [2.0, 17.4]], velocity: 1.76}
  - {name: walker_33, position: [22.2, 14.2], waypoints: [[2.0, 14.2], [38.0, 14.2]], velocity: 1.78}
  - {name: walker_34, position: [4.8, 22.8], waypoints: [[2.0, 22.8], [38.0, 22.8]], velocity: 1.70}
  - {name: walker_35, position: [18.8, 15.0], waypoints: [[2.0, 15.0], [38.0, 15.0]], velocity: 1.32}
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    waypoints: [[6.0, 10.0], [34.0, 10.0], [34.0, 30.0], [6.0, 30.0], [20.0, 20.0]]
  survey_speed: 3.0
  survey_duration: 0.0
  engage_time: 34.0
  engage: service
