# mavros_bridge defaults (docs/nodes/mavros_bridge.md): the MAVROS subset over pymavlink; run the node as "mavros".
fcu_url: udp://:14540@127.0.0.1:14557   # as MAVROS writes it (PX4 SITL's onboard link); with a remote
                           # only that address is read and written, without one the peer is learnt
system_id: 1               # our MAVLink ids (MAVROS's defaults); ?ids= in fcu_url overrides them
component_id: 240
target_system_id: 1        # the autopilot; MAVLink from other systems is ignored and counted
target_component_id: 1
conn_timeout: 1.5          # s without any message from the autopilot -> connected false (< 2 s)
command_timeout: 2.0       # s to wait for a COMMAND_ACK
heartbeat_rate: 1.0        # Hz, our GCS heartbeat
frame_id: map
child_frame_id: base_link
publish_tf: true           # tf frame_id -> child_frame_id from the local position
max_setpoint_distance: 1000.0  # m from the last reported position; farther setpoints are refused
signing_key: ""            # MAVLink 2 signing: 64 hex digits or a passphrase (its SHA-256); "": off
