"""Typed, range-checked private parameters: a bad value stops the node naming the parameter.

Each node declares its parameters once, as a module-level tuple of ``Param`` (name, default,
type, one-line doc, range), and reads them with ``read_params``; ``scripts/param_tables``
writes the node's config YAML and documentation table from the same tuple.

Every parameter a node reads goes through ``get_param``, which records its name; after the node
is built, ``run_node`` warns once about each private parameter on the server that no
``get_param`` read (a typo, or a name of another package). Older names (the authors' launch
files) are accepted through ``Alias``: the value is converted to the current parameter with one
deprecation warning naming both. ``ignore_params`` accepts names that have no effect here, with
one warning each saying why.
"""
import math
from dataclasses import dataclass
from types import SimpleNamespace

import rospy


class ParameterError(ValueError):
    """A private parameter with a wrong type or an out-of-range value; ``name`` is the parameter's."""

    def __init__(self, message, name=None):
        super().__init__(message)
        self.name = name


class Alias:
    """An older name of a parameter: ``convert(raw value)`` gives the current parameter's value
    (raise ``ParameterError`` for a value it cannot take); ``note`` is added to the warning (say
    there when the value is unsafe)."""

    def __init__(self, name, convert=None, note=""):
        self.name, self.convert, self.note = name, convert or (lambda value: value), note


class Depends:
    """The range of a parameter that depends on those declared before it: ``check(value, values)``,
    ``values`` the namespace of the parameters read so far."""

    def __init__(self, check):
        self.check = check


@dataclass(frozen=True)
class Param:
    """One private parameter, declared once: read by ``read_params``, written to the node's
    config YAML and its documentation table by ``scripts/param_tables``.

    ``kind`` is bool, int, float, str, list, dict (or object: any); ``valid(value)`` must hold (a
    ``Depends`` for a range given by earlier parameters), ``expectation`` is its human text ("> 0",
    "one of a, b"), used in the error and the table. ``aliases`` are older names (``Alias``);
    one that is set wins over ``~name``. ``group`` names the documentation table the parameter is
    listed in. ``in_config`` false: the default depends on something else (``default_note``
    says what), so the config YAML shows the parameter commented out.
    """

    name: str
    default: object
    kind: type
    doc: str
    valid: object = None
    expectation: str = ""
    aliases: tuple = ()
    group: str = ""
    in_config: bool = True
    default_note: str = ""


_read = set()  # private names read by get_param / ignore_params (without the "~")


def _has(name):
    return rospy.has_param("~" + name)


def get_param(name, default, kind, valid=None, expectation="", aliases=()):
    """Read ``~name`` as ``kind`` (bool, int, float, str, list); ``valid(value)`` must hold.

    ``expectation`` is the human text of ``valid`` ("> 0", "one of a, b") used in the error.
    ``aliases`` are older names (``Alias``): one that is set wins over ``~name``, which the node's
    config YAML always sets (an older name is only ever set on purpose, over the config).
    """
    _read.add(name)
    value, source = rospy.get_param("~" + name, default), name
    for alias in aliases:
        _read.add(alias.name)
        if _has(alias.name):
            raw = rospy.get_param("~" + alias.name)
            value, source = alias.convert(raw), alias.name
            rospy.logwarn("parameter ~%s is deprecated: read as ~%s = %r; set ~%s instead%s", alias.name, name,
                          value, name, f" ({alias.note})" if alias.note else "")
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kind) or (kind in (int, float) and isinstance(value, bool)):
        raise ParameterError(
            f"parameter ~{source} must be of type {kind.__name__}, got {value!r} ({type(value).__name__})", name)
    if valid is not None and not valid(value):
        raise ParameterError(f"parameter ~{source} = {value!r} is out of range: must be {expectation}", name)
    return value


def read_params(declarations, defaults=None):
    """Read every ``Param`` of ``declarations`` in order with ``get_param``; a namespace of the
    values by name. ``defaults`` (name -> value) replaces declared defaults (a scenario's)."""
    values = SimpleNamespace()
    for param in declarations:
        valid = param.valid
        if isinstance(valid, Depends):
            valid = lambda value, check=valid.check: check(value, values)  # noqa: E731
        default = (defaults or {}).get(param.name, param.default)
        setattr(values, param.name, get_param(param.name, default, param.kind, valid, param.expectation,
                                              param.aliases))
    return values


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
