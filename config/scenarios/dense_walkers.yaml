# A dense walking crowd: 30 social-force walkers (numpy default_rng(3)) going back and forth between
# random points of a 34 m x 34 m square at 0.7-1.4 m/s, among 6 standing people.
# Format: docs/simulator.md, Scenario files.
ground:
  seed: 3
people:
  - {name: standing_0, position: [20.0, 20.0]}
  - {name: standing_1, position: [21.0, 20.5]}
  - {name: standing_2, position: [30.0, 14.0]}
  - {name: standing_3, position: [12.0, 33.0]}
  - {name: standing_4, position: [35.0, 35.0]}
  - {name: standing_5, position: [34.5, 36.0]}
walkers:
  - {name: walker_0, position: [10.9, 16.1], waypoints: [[35.2, 27.8], [10.9, 16.1]], velocity: 0.77}
  - {name: walker_1, position: [22.7, 24.3], waypoints: [[13.4, 33.0], [22.7, 24.3]], velocity: 0.78}
  - {name: walker_2, position: [21.3, 25.6], waypoints: [[22.6, 28.0], [21.3, 25.6]], velocity: 1.22}
  - {name: walker_3, position: [40.5, 17.7], waypoints: [[30.1, 31.7], [40.5, 17.7]], velocity: 0.90}
  - {name: walker_4, position: [8.1, 41.1], waypoints: [[18.1, 18.7], [8.1, 41.1]], velocity: 1.32}
  - {name: walker_5, position: [27.9, 24.0], waypoints: [[34.3, 9.0], [27.9, 24.0]], velocity: 1.19}
  - {name: walker_6, position: [20.7, 11.1], waypoints: [[30.5, 39.7], [20.7, 11.1]], velocity: 0.85}
  - {name: walker_7, position: [29.4, 18.1], waypoints: [[33.2, 32.6], [29.4, 18.1]], velocity: 0.85}
  - {name: walker_8, position: [36.2, 30.4], waypoints: [[31.2, 35.9], [36.2, 30.4]], velocity: 1.00}
  - {name: walker_9, position: [33.8, 37.9], waypoints: [[11.5, 36.9], [33.8, 37.9]], velocity: 0.98}
  - {name: walker_10, position: [24.3, 13.0], waypoints: [[31.7, 17.9], [24.3, 13.0]], velocity: 1.31}
  - {name: walker_11, position: [17.4, 27.1], waypoints: [[21.6, 28.8], [17.4, 27.1]], velocity: 0.84}
  - {name: walker_12, position: [14.1, 33.4], waypoints: [[33.6, 27.3], [14.1, 33.4]], velocity: 1.34}
  - {name: walker_13, position: [15.0, 36.9], waypoints: [[13.7, 40.8], [15.0, 36.9]], velocity: 1.14}
  - {name: walker_14, position: [28.6, 41.0], waypoints: [[34.8, 34.9], [28.6, 41.0]], velocity: 0.74}
  - {name: walker_15, position: [20.6, 10.9], waypoints: [[14.6, 15.3], [20.6, 10.9]], velocity: 1.30}
  - {name: walker_16, position: [12.3, 18.1], waypoints: [[24.8, 36.9], [12.3, 18.1]], velocity: 1.38}
  - {name: walker_17, position: [32.1, 15.3], waypoints: [[26.5, 32.0], [32.1, 15.3]], velocity: 0.74}
  - {name: walker_18, position: [31.1, 20.5], waypoints: [[28.0, 30.8], [31.1, 20.5]], velocity: 1.17}
  - {name: walker_19, position: [25.8, 26.9], waypoints: [[14.7, 24.8], [25.8, 26.9]], velocity: 0.79}
  - {name: walker_20, position: [24.3, 26.2], waypoints: [[34.3, 21.4], [24.3, 26.2]], velocity: 0.71}
  - {name: walker_21, position: [25.9, 15.0], waypoints: [[33.2, 21.2], [25.9, 15.0]], velocity: 0.97}
  - {name: walker_22, position: [38.9, 21.4], waypoints: [[19.9, 19.8], [38.9, 21.4]], velocity: 1.04}
  - {name: walker_23, position: [11.2, 26.6], waypoints: [[39.3, 27.1], [11.2, 26.6]], velocity: 1.22}
  - {name: walker_24, position: [40.2, 36.6], waypoints: [[33.3, 35.6], [40.2, 36.6]], velocity: 1.27}
  - {name: walker_25, position: [16.6, 24.4], waypoints: [[19.7, 16.9], [16.6, 24.4]], velocity: 1.10}
  - {name: walker_26, position: [18.8, 29.0], waypoints: [[27.8, 11.5], [18.8, 29.0]], velocity: 1.01}
  - {name: walker_27, position: [21.3, 32.0], waypoints: [[11.0, 13.7], [21.3, 32.0]], velocity: 1.06}
  - {name: walker_28, position: [21.8, 30.6], waypoints: [[19.3, 14.7], [21.8, 30.6]], velocity: 1.35}
  - {name: walker_29, position: [16.3, 13.0], waypoints: [[17.5, 19.6], [16.3, 13.0]], velocity: 0.86}
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    lawnmower: {origin: [12.0, 12.0], size: [26.0, 26.0], spacing: 13.0}
  survey_speed: 3.0
  survey_duration: 40.0
  engage_time: 45.0
  engage: service
