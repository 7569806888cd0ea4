# SP1-like: a dense static crowd (the authors' SP1 world is not in the shared data): 61 standing
# people in 8 clusters of 6-10 (normal, sigma 1.6 m, numpy default_rng(1)) over 30 m x 25 m, with
# free ground between the clusters. Mission as in the authors' runs: take-off to 10 m, survey over
# the crowd, then the landing commander. Format: docs/simulator.md, Scenario files.
ground:
  seed: 1
people:
  - {name: nurse_0, position: [15.3, 24.5], yaw: -0.6}
  - {name: nurse_1, position: [11.9, 25.4], yaw: -1.8}
  - {name: nurse_2, position: [14.7, 23.1], yaw: -1.5}
  - {name: nurse_3, position: [14.9, 24.6], yaw: 1.6}
  - {name: nurse_4, position: [14.5, 24.0], yaw: -1.4}
  - {name: nurse_5, position: [14.9, 22.8], yaw: -0.1}
  - {name: nurse_6, position: [13.7, 23.2], yaw: 3.0}
  - {name: nurse_7, position: [15.0, 24.1], yaw: 2.9}
  - {name: nurse_8, position: [19.0, 29.7], yaw: 0.6}
  - {name: nurse_9, position: [21.3, 30.3], yaw: -1.5}
  - {name: nurse_10, position: [22.3, 33.4], yaw: 2.1}
  - {name: nurse_11, position: [20.2, 29.4], yaw: 0.1}
  - {name: nurse_12, position: [25.3, 31.0], yaw: 0.1}
  - {name: nurse_13, position: [23.1, 29.2], yaw: 1.6}
  - {name: nurse_14, position: [19.4, 30.3], yaw: -2.2}
  - {name: nurse_15, position: [22.2, 28.0], yaw: 2.0}
  - {name: nurse_16, position: [30.5, 20.7], yaw: 1.4}
  - {name: nurse_17, position: [31.2, 21.2], yaw: 2.1}
  - {name: nurse_18, position: [31.4, 20.3], yaw: -1.4}
  - {name: nurse_19, position: [31.5, 22.0], yaw: -1.8}
  - {name: nurse_20, position: [28.0, 21.5], yaw: 0.9}
  - {name: nurse_21, position: [30.1, 22.4], yaw: 1.9}
  - {name: nurse_22, position: [33.4, 34.4], yaw: -2.1}
  - {name: nurse_23, position: [38.0, 33.5], yaw: -0.8}
  - {name: nurse_24, position: [34.7, 35.2], yaw: -1.1}
  - {name: nurse_25, position: [36.4, 35.4], yaw: 1.2}
  - {name: nurse_26, position: [35.4, 31.6], yaw: -2.0}
  - {name: nurse_27, position: [35.8, 33.3], yaw: -0.6}
  - {name: nurse_28, position: [37.2, 34.3], yaw: -3.1}
  - {name: nurse_29, position: [33.4, 32.1], yaw: -1.5}
  - {name: nurse_30, position: [37.4, 35.1], yaw: -0.5}
  - {name: nurse_31, position: [25.8, 40.1], yaw: -2.3}
  - {name: nurse_32, position: [23.7, 40.5], yaw: -0.8}
  - {name: nurse_33, position: [25.0, 41.4], yaw: -0.5}
  - {name: nurse_34, position: [25.8, 41.1], yaw: 1.0}
  - {name: nurse_35, position: [28.0, 40.6], yaw: -0.3}
  - {name: nurse_36, position: [24.6, 37.6], yaw: 0.5}
  - {name: nurse_37, position: [28.8, 39.8], yaw: 2.1}
  - {name: nurse_38, position: [24.9, 40.2], yaw: 1.4}
  - {name: nurse_39, position: [25.7, 41.4], yaw: -0.8}
  - {name: nurse_40, position: [17.0, 42.1], yaw: 0.6}
  - {name: nurse_41, position: [14.4, 36.0], yaw: 2.6}
  - {name: nurse_42, position: [16.9, 36.7], yaw: 1.2}
  - {name: nurse_43, position: [15.2, 37.4], yaw: 0.0}
  - {name: nurse_44, position: [16.9, 37.4], yaw: -2.6}
  - {name: nurse_45, position: [16.4, 37.7], yaw: -0.1}
  - {name: nurse_46, position: [39.9, 23.9], yaw: 2.9}
  - {name: nurse_47, position: [40.8, 23.3], yaw: 0.8}
  - {name: nurse_48, position: [39.6, 24.7], yaw: 1.2}
  - {name: nurse_49, position: [40.5, 22.1], yaw: 0.1}
  - {name: nurse_50, position: [41.3, 23.1], yaw: -1.2}
  - {name: nurse_51, position: [38.3, 22.6], yaw: -0.6}
  - {name: nurse_52, position: [39.4, 26.6], yaw: 2.7}
  - {name: nurse_53, position: [38.1, 24.3], yaw: -1.9}
  - {name: nurse_54, position: [35.2, 46.3], yaw: 2.5}
  - {name: nurse_55, position: [31.1, 45.8], yaw: -3.0}
  - {name: nurse_56, position: [31.9, 46.2], yaw: -1.2}
  - {name: nurse_57, position: [32.0, 46.3], yaw: 3.1}
  - {name: nurse_58, position: [29.3, 47.3], yaw: -1.5}
  - {name: nurse_59, position: [31.1, 44.1], yaw: 2.2}
  - {name: nurse_60, position: [33.0, 48.1], yaw: 0.7}
mission:
  home: [0.0, 0.0]
  takeoff_altitude: 10.0
  survey:
    waypoints: [[14.0, 24.0], [30.0, 22.0], [36.0, 34.0], [26.0, 40.0], [22.0, 30.0]]
  survey_speed: 3.0
  survey_duration: 80.0
  engage_time: 90.0
  engage: service
