"""What the nodes' callbacks share: error lines throttled per kind, and a guard that keeps an
exception in a callback from ending its node (a raising rospy.Timer callback ends the timer, and
one inside message_filters' synchronizer would leave its lock held)."""
import functools
import math
import re
import time
import traceback

import rospy

_NUMBERS = re.compile(r"[-+]?\d[\d.eE+-]*")


class ThrottledLog:
    """``log(text)``: at most one line per kind every ``period`` s, each prefixed by ``prefix``.
    The kind is ``key``, or the text with its numbers masked, so that one fault repeating with
    other values stays one line a period; ever new texts (hostile input) cannot grow the table
    past MAX_KINDS."""
    MAX_KINDS = 256

    def __init__(self, prefix, period):
        self.prefix, self.period, self.last = prefix, period, {}

    def __call__(self, text, level=rospy.logerr, key=None):
        key = _NUMBERS.sub("#", text) if key is None else key
        now = time.monotonic()
        if now - self.last.get(key, -math.inf) < self.period:
            return
        if len(self.last) >= self.MAX_KINDS:
            self.last.clear()
        self.last[key] = now
        level(self.prefix + text)


def guarded(fallback=None):
    """Decorator of a node's callback method: whatever it raises is logged through the node's
    ``self.log`` (a ThrottledLog) with the callback's name and where it failed, its input is
    dropped and ``fallback()`` is returned (a service's answer; None without one)."""
    def wrap(callback):
        @functools.wraps(callback)
        def run(self, *args):
            try:
                return callback(self, *args)
            except Exception as error:  # noqa: BLE001 -- the last line of defence of a running node
                where = traceback.extract_tb(error.__traceback__)[-1]
                self.log(f"{callback.__name__} dropped its input: unexpected {type(error).__name__}: {error} "
                         f"(in {where.name}, {where.filename}:{where.lineno})", key=callback.__name__)
                return fallback() if fallback else None
        return run
    return wrap
