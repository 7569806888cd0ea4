# MAVROS's home_position/home: the FCU's HOME_POSITION.
std_msgs/Header header

geographic_msgs/GeoPoint geo        # WGS 84
geometry_msgs/Point position        # local frame (ENU), m
geometry_msgs/Quaternion orientation
geometry_msgs/Vector3 approach      # local frame, m
