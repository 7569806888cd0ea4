"""Typed, range-checked private parameters: a bad value stops the node naming the parameter."""
import rospy


class ParameterError(ValueError):
    """A private parameter with a wrong type or an out-of-range value."""


def get_param(name, default, kind, valid=None, expectation=""):
    """Read ``~name`` as ``kind`` (bool, int, float, str, list); ``valid(value)`` must hold.

    ``expectation`` is the human text of ``valid`` ("> 0", "one of a, b") used in the error.
    """
    value = rospy.get_param("~" + name, default)
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kind) or (kind in (int, float) and isinstance(value, bool)):
        raise ParameterError(
            f"parameter ~{name} must be of type {kind.__name__}, got {value!r} ({type(value).__name__})")
    if valid is not None and not valid(value):
        raise ParameterError(f"parameter ~{name} = {value!r} is out of range: must be {expectation}")
    return value


def run_node(name, node_class):
    """Entry point of every node script: init, build the node (parameters checked), spin."""
    rospy.init_node(name)
    try:
        node_class()
    except ParameterError as error:
        rospy.logfatal(str(error))
        raise SystemExit(2)
    rospy.spin()
