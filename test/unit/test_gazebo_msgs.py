"""The gazebo_msgs in use (compat subset or real Gazebo) must be wire-compatible with gazebo_ros's."""
from gazebo_msgs.msg import ModelStates
from geometry_msgs.msg import Pose, Twist


def test_model_states_md5_equals_gazebo_ros():
    assert ModelStates._md5sum == "48c080191eb15c41858319b4d8a609c2"
    assert ModelStates._type == "gazebo_msgs/ModelStates"


def test_model_states_fields_are_names_poses_and_twists():
    assert ModelStates.__slots__ == ["name", "pose", "twist"]
    assert ModelStates._slot_types == ["string[]", "geometry_msgs/Pose[]", "geometry_msgs/Twist[]"]
    msg = ModelStates(name=["Nurse_0"], pose=[Pose()], twist=[Twist()])
    assert msg.pose[0].orientation.w == 0.0 and msg.name == ["Nurse_0"]
