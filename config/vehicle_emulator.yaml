# vehicle_emulator parameters, each with its default (docs/nodes/vehicle_emulator.md). Written by
# scripts/param_tables from the declaration in the node's source: change it there.
link_url: 'udp://:14557@127.0.0.1:14540'  # its link, in fcu_url syntax (see [mavros_bridge](mavros_bridge.md#fcu_url)): PX4 SITL's onboard port, talking to MAVROS's
system_id: 1                  # its MAVLink system id (?ids= in link_url overrides it) (in 1..255)
component_id: 1               # its MAVLink component id (in 1..255)
rate: 50.0                    # steps (and LOCAL_POSITION_NED) per second of ROS time (in 1..1000 Hz)
max_speed_xy: 5.0             # m/s (MPC_XY_CRUISE) (a finite number > 0)
max_speed_up: 3.0             # m/s (MPC_Z_VEL_MAX_UP) (a finite number > 0)
max_speed_down: 1.5           # m/s (MPC_Z_VEL_MAX_DN) (a finite number > 0)
max_accel_xy: 3.0             # m/s² (MPC_ACC_HOR) (a finite number > 0)
max_accel_z: 3.0              # m/s² (a finite number > 0)
position_gain: 1.0            # 1/s (MPC_XY_P, MPC_Z_P) (a finite number > 0)
max_yaw_rate_deg: 45.0        # deg/s (MPC_YAWRAUTO_MAX) (a finite number > 0)
land_speed: 0.7               # m/s, AUTO.LAND descent (MPC_LAND_SPEED) (a finite number > 0)
takeoff_altitude: 2.5         # m, AUTO.TAKEOFF height (MIS_TAKEOFF_ALT) (a finite number > 0)
stream_timeout: 0.5           # s: a longer setpoint gap breaks the OFFBOARD stream (< 2 Hz) (a finite number > 0)
stream_min_duration: 1.0      # s of stream before OFFBOARD is accepted (a finite number > 0)
land_detect_time: 1.0         # s on the ground and still -> landed (a finite number > 0)
disarm_delay: 2.0             # s landed -> auto-disarm (COM_DISARM_LAND) (a finite number > 0)
tilt: true                    # roll/pitch from the acceleration (false: the vehicle stays level)
attitude_time_constant: 0.15  # s, first-order lag of roll/pitch behind the acceleration (about 1 / MC_ROLL_P); 0: none (in [0, 10] s)
signing_key: ''               # MAVLink 2 signing of its link, as mavros_bridge's; empty: off
