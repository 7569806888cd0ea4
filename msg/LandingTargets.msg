# Landing candidates published by the landing commander, best first.
std_msgs/Header header
LandingTarget[] targets
int32 active_index    # index in targets of the target being flown to, -1 if none
