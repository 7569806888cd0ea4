"""Typed, range-checked private parameters: a bad value stops the node naming the parameter.

Every parameter a node reads goes through ``get_param``, which records its name; after the node
is built, ``run_node`` warns once about each private parameter on the server that no
``get_param`` read (a typo, or a name of another package). Older names (the authors' launch
files) are accepted through ``Alias``: the value is converted to the current parameter with one
deprecation warning naming both. ``ignore_params`` accepts names that have no effect here, with
one warning each saying why.
"""
import math

import rospy


class ParameterError(ValueError):
    """A private parameter with a wrong type or an out-of-range value."""


class Alias:
    """An older name of a parameter: ``convert(raw value)`` gives the current parameter's value
    (raise ``ParameterError`` for a value it cannot take); ``note`` is added to the warning (say
    there when the value is unsafe)."""

    def __init__(self, name, convert=None, note=""):
        self.name, self.convert, self.note = name, convert or (lambda value: value), note


_read = set()  # private names read by get_param / ignore_params (without the "~")


def _has(name):
    return rospy.has_param("~" + name)


def get_param(name, default, kind, valid=None, expectation="", aliases=()):
    """Read ``~name`` as ``kind`` (bool, int, float, str, list); ``valid(value)`` must hold.

    ``expectation`` is the human text of ``valid`` ("> 0", "one of a, b") used in the error.
    ``aliases`` are older names (``Alias``), read when ``~name`` is not set.
    """
    _read.add(name)
    value, source = rospy.get_param("~" + name, default), name
    for alias in aliases:
        _read.add(alias.name)
        if _has(alias.name) and not _has(name):
            raw = rospy.get_param("~" + alias.name)
            value, source = alias.convert(raw), alias.name
            rospy.logwarn("parameter ~%s is deprecated: read as ~%s = %r; set ~%s instead%s", alias.name, name,
                          value, name, f" ({alias.note})" if alias.note else "")
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kind) or (kind in (int, float) and isinstance(value, bool)):
        raise ParameterError(
            f"parameter ~{source} must be of type {kind.__name__}, got {value!r} ({type(value).__name__})")
    if valid is not None and not valid(value):
        raise ParameterError(f"parameter ~{source} = {value!r} is out of range: must be {expectation}")
    return value


def ignore_params(reasons):
    """Accept the private parameters named in ``reasons`` (name -> why it has no effect here),
    with one warning each for those that are set."""
    for name, why in reasons.items():
        _read.add(name)
        if _has(name):
            rospy.logwarn("parameter ~%s has no effect in this node (%s); remove it", name, why)


def finite(check):
    """``check`` for finite numbers only (inf and nan are refused whatever ``check`` says)."""
    return lambda value: math.isfinite(value) and check(value)


def unknown_params():
    """Private parameters on the server that the node did not read, sorted."""
    prefix = rospy.get_name().rstrip("/") + "/"
    names = (name[len(prefix):] for name in rospy.get_param_names() if name.startswith(prefix))
    return sorted(name for name in names
                  if name not in _read and not any(name.startswith(read + "/") for read in _read))


def run_node(name, node_class):
    """Entry point of every node script: init, build the node (parameters checked), spin."""
    rospy.init_node(name)
    try:
        node_class()
    except ParameterError as error:
        rospy.logfatal(str(error))
        raise SystemExit(2)
    for unknown in unknown_params():
        rospy.logwarn("parameter ~%s is not a parameter of %s: ignored (misspelt? see the node's documentation)",
                      unknown, rospy.get_name())
    rospy.spin()
