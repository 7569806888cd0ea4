# mavros_bridge parameters, each with its default (docs/nodes/mavros_bridge.md). Written by
# scripts/param_tables from the declaration in the node's source: change it there.
fcu_url: 'udp://:14540@127.0.0.1:14557'  # the link, MAVROS syntax (see below): with a remote only that address is read and written, without one the peer is learnt
system_id: 1                  # our MAVLink system id (?ids= in fcu_url overrides it) (in 1..255)
component_id: 240             # our MAVLink component id (in 1..255)
target_system_id: 1           # the autopilot's system id; MAVLink from other systems is ignored and counted (in 1..255)
target_component_id: 1        # the autopilot's component id (in 1..255)
conn_timeout: 1.5             # s without any message from the autopilot -> connected false (in (0, 1.9] s (connected must drop within 2 s of link loss))
command_timeout: 2.0          # s to wait for a COMMAND_ACK (a finite number > 0)
heartbeat_rate: 1.0           # Hz, our GCS heartbeat (in 0.1..50 Hz)
frame_id: map                 # frame of the pose and home (a non-empty frame name)
child_frame_id: base_link     # child frame of the tf (a non-empty frame name)
publish_tf: true              # tf frame_id -> child_frame_id from the local position (false: as stock MAVROS, local_position/tf/send: false)
max_setpoint_distance: 1000.0  # m: the farthest a setpoint may lie from the vehicle's last reported position (a finite distance > 0 m)
signing_key: ''               # MAVLink 2 signing: 64 hex digits are the 32-byte key, any other text a passphrase whose SHA-256 is the key; empty: no signing
