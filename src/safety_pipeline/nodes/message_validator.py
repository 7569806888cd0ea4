"""message_validator: checks grids, clouds or images with the package's conversions.

Every message on ``~input`` is converted to numpy and back; a valid one is republished on
``~output`` (identical content), a malformed one is dropped with one log line and its reason
published on ``~rejected``. Useful in front of any node to see why a producer's output is
refused, and the harness's first rostest.
"""
import rospy
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import Image, PointCloud2
from std_msgs.msg import String

from safety_pipeline import conversions
from safety_pipeline.nodes.params import Param, read_params


def _grid_roundtrip(msg, _fields):
    array, meta = conversions.grid_to_array(msg)
    out = conversions.array_to_grid(array, meta, stamp=msg.header.stamp)
    out.info.map_load_time = msg.info.map_load_time
    return out


def _cloud_roundtrip(msg, fields):
    points = conversions.cloud_to_array(msg, fields)
    return conversions.array_to_cloud(points, fields, header=msg.header)


def _image_roundtrip(msg, _fields):
    array = conversions.image_to_array(msg)
    return conversions.array_to_image(array, msg.encoding, header=msg.header)


_KINDS = {
    "grid": (OccupancyGrid, _grid_roundtrip),
    "cloud": (PointCloud2, _cloud_roundtrip),
    "image": (Image, _image_roundtrip),
}
PARAMS = (
    Param("kind", "grid", str, "what `~input` carries: `grid` (OccupancyGrid), `cloud` (PointCloud2) or `image`",
          lambda v: v in _KINDS, "one of " + ", ".join(_KINDS)),
    Param("fields", ["x", "y", "z"], list, "cloud fields to require (`kind: cloud`)",
          lambda v: len(v) > 0 and all(isinstance(f, str) for f in v), "a non-empty list of field names"),
)


class MessageValidator:
    def __init__(self):
        p = read_params(PARAMS)
        self.fields = tuple(p.fields)
        msg_type, self.roundtrip = _KINDS[p.kind]
        self.accepted = 0
        self.rejected = 0
        self.output_pub = rospy.Publisher("~output", msg_type, queue_size=10)
        self.rejected_pub = rospy.Publisher("~rejected", String, queue_size=10)
        self.subscriber = rospy.Subscriber("~input", msg_type, self.on_message, queue_size=10)

    def on_message(self, msg):
        try:
            out = self.roundtrip(msg, self.fields)
        except conversions.ConversionError as error:
            self.rejected += 1
            rospy.logerr("message_validator: dropped message on %s: %s",
                         self.subscriber.resolved_name, error)
            self.rejected_pub.publish(String(data=str(error)))
            return
        self.accepted += 1
        self.output_pub.publish(out)
