"""The mavros_msgs in use (compat subset or real MAVROS) must be wire-compatible with MAVROS >= 1.5."""
import rosbag
from mavros_msgs.msg import ExtendedState, HomePosition, State
from mavros_msgs.srv import CommandBool, SetMode

MAVROS_MD5 = {
    State: "65cd0a9fff993b062b91e354554ec7e9",
    ExtendedState: "ae780b1800fe17b917369d21b90058bd",
    HomePosition: "c1167922de8c97acdb0ec714c1dba774",
    SetMode: "e4f18fa93379f9ff1780d270ce110203",
    CommandBool: "e09abbb4e5bae6b558e5010966eb6e9e",
}


def test_md5_sums_equal_real_mavros():
    for msg_type, md5 in MAVROS_MD5.items():
        assert msg_type._md5sum == md5, msg_type._type


def test_state_md5_equals_the_one_recorded_in_the_shared_bags(shared_bags):
    with rosbag.Bag(str(shared_bags / "DynamicStride.bag")) as bag:
        recorded = {c.md5sum for c in bag._get_connections(topics=["/mavros/state"])}
    assert recorded == {State._md5sum}


def test_constants_used_by_the_pipeline():
    assert State.MODE_PX4_OFFBOARD == "OFFBOARD" and State.MODE_PX4_LAND == "AUTO.LAND"
    assert ExtendedState.LANDED_STATE_ON_GROUND == 1 and ExtendedState.LANDED_STATE_IN_AIR == 2
    assert ExtendedState.VTOL_STATE_MC == 3
