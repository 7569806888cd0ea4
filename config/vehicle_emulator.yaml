# vehicle_emulator defaults (docs/nodes/vehicle_emulator.md): a PX4-like multirotor; limits named after PX4 parameters.
link_url: udp://:14557@127.0.0.1:14540   # fcu_url syntax: bind :14557 (PX4 SITL's), talk to :14540
system_id: 1
component_id: 1
rate: 50.0                 # Hz of ROS time (sim time with use_sim_time)
max_speed_xy: 5.0          # m/s (MPC_XY_CRUISE)
max_speed_up: 3.0          # m/s (MPC_Z_VEL_MAX_UP)
max_speed_down: 1.5        # m/s (MPC_Z_VEL_MAX_DN)
max_accel_xy: 3.0          # m/s^2 (MPC_ACC_HOR)
max_accel_z: 3.0           # m/s^2
position_gain: 1.0         # 1/s (MPC_XY_P, MPC_Z_P)
max_yaw_rate_deg: 45.0     # deg/s (MPC_YAWRAUTO_MAX)
land_speed: 0.7            # m/s (MPC_LAND_SPEED)
takeoff_altitude: 2.5      # m (MIS_TAKEOFF_ALT)
stream_timeout: 0.5        # s: a longer setpoint gap breaks the OFFBOARD stream (< 2 Hz)
stream_min_duration: 1.0   # s of stream before OFFBOARD is accepted
land_detect_time: 1.0      # s on the ground and still -> landed
disarm_delay: 2.0          # s landed -> auto-disarm (COM_DISARM_LAND)
tilt: true                 # roll/pitch follow the horizontal acceleration
signing_key: ""            # MAVLink 2 signing, as mavros_bridge's (docs/nodes/mavros_bridge.md); "": off
