# One tracked person (people_tracker): constant-velocity Kalman state in the header's frame.
uint32 id                      # stable while the person stays tracked; never reused
geometry_msgs/Point position   # m, on the ground (z = 0)
geometry_msgs/Vector3 velocity # m/s (z = 0)
float64[16] covariance         # row-major 4x4 covariance of (x, y, vx, vy), m^2, m^2/s, m^2/s^2
uint32 hits                    # clouds in which the person was detected
float64 last_seen              # s since the person was last detected (0: in this cloud)
