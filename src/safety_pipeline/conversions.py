"""ROS message <-> numpy conversions used by every node (one module, one direction per function).

Occupancy grids
    ``grid_to_array`` returns an ``int8`` array of shape ``(height, width)``: **row = y,
    column = x**, ``array[0, 0]`` is the cell whose corner is the grid origin, and cell
    ``(r, c)`` covers ``x in [ox + c*res, ox + (c+1)*res)``, ``y in [oy + r*res, oy + (r+1)*res)``.
    This is the memory layout of ``OccupancyGrid.data`` (row-major, starting at the origin), so
    no flip happens anywhere. Values: -1 unknown, 0..100 occupancy probability.
    Only axis-aligned grids are supported; an all-zero origin quaternion (what many publishers,
    the authors' bags included, leave in an unset Pose) is read as the identity.

Point clouds
    ``cloud_to_array`` returns an ``(N, k)`` float array of the named fields, whatever their
    numeric type, endianness and padding; ``array_to_cloud`` packs float32 fields.

Images
    ``image_to_array`` / ``array_to_image`` for ``bgr8``, ``rgb8``, ``mono8``, ``bgra8`` and
    ``rgba8`` (ZED; conversion to the first three drops alpha) without cv_bridge (Debian's
    cv_bridge is built against numpy 1 and does not import under numpy 2).

Every malformed input raises :class:`ConversionError` with a message naming what is wrong.
"""
import math
from dataclasses import dataclass

import numpy as np
from geometry_msgs.msg import Pose
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import Image, PointCloud2, PointField
from std_msgs.msg import Header


class ConversionError(ValueError):
    """A message that cannot be converted; the text says which field is wrong and why."""


# --------------------------------------------------------------------------- occupancy grids

@dataclass(frozen=True)
class GridMeta:
    """Geometry of an axis-aligned grid: cell size (m), origin corner (m) and frame."""

    resolution: float
    origin_x: float
    origin_y: float
    frame_id: str = "map"
    origin_z: float = 0.0

    def cell_centers(self, rows, cols):
        """Map-frame (x, y) of the centres of cells (rows, cols); works on arrays."""
        x = self.origin_x + (np.asarray(cols) + 0.5) * self.resolution
        y = self.origin_y + (np.asarray(rows) + 0.5) * self.resolution
        return x, y

    def world_to_cell(self, x, y):
        """(row, col) of the cell containing map-frame point (x, y); may lie outside the grid."""
        col = np.floor((np.asarray(x) - self.origin_x) / self.resolution).astype(np.int64)
        row = np.floor((np.asarray(y) - self.origin_y) / self.resolution).astype(np.int64)
        return row, col


_IDENTITY_TOLERANCE = 1e-6


def _check_axis_aligned(q):
    values = (q.x, q.y, q.z, q.w)
    if not all(math.isfinite(v) for v in values):
        raise ConversionError(f"grid origin orientation is not finite: {values}")
    if values == (0.0, 0.0, 0.0, 0.0):
        return
    norm = math.sqrt(sum(v * v for v in values))
    if abs(norm - 1.0) > 1e-3:
        raise ConversionError(f"grid origin orientation is not a unit quaternion (norm {norm:.6f})")
    if abs(q.x) > _IDENTITY_TOLERANCE or abs(q.y) > _IDENTITY_TOLERANCE or abs(q.z) > _IDENTITY_TOLERANCE:
        raise ConversionError(
            f"grid origin is rotated (quaternion {values}); only axis-aligned grids are supported")


def grid_to_array(msg):
    """OccupancyGrid -> (int8 array (height, width), GridMeta). See the module docstring."""
    info = msg.info
    res = info.resolution
    if not math.isfinite(res) or res <= 0.0:
        raise ConversionError(f"grid resolution must be a positive finite number, got {res}")
    origin = info.origin.position
    if not all(math.isfinite(v) for v in (origin.x, origin.y, origin.z)):
        raise ConversionError(f"grid origin position is not finite: ({origin.x}, {origin.y}, {origin.z})")
    _check_axis_aligned(info.origin.orientation)
    width, height = int(info.width), int(info.height)
    expected = width * height
    if len(msg.data) != expected:
        raise ConversionError(
            f"grid data length {len(msg.data)} does not equal width x height = {width} x {height} = {expected}")
    data = msg.data
    if isinstance(data, (bytes, bytearray)):
        array = np.frombuffer(data, dtype=np.int8)
    else:
        array = np.asarray(data, dtype=np.int8)
    array = array.reshape(height, width)
    meta = GridMeta(resolution=float(res), origin_x=float(origin.x), origin_y=float(origin.y),
                    frame_id=msg.header.frame_id, origin_z=float(origin.z))
    return array, meta


def array_to_grid(array, meta, stamp=None):
    """(array (height, width), GridMeta) -> OccupancyGrid; values are clipped into int8 range."""
    array = np.asarray(array)
    if array.ndim != 2:
        raise ConversionError(f"grid array must be 2-D (height, width), got shape {array.shape}")
    if not math.isfinite(meta.resolution) or meta.resolution <= 0.0:
        raise ConversionError(f"grid resolution must be a positive finite number, got {meta.resolution}")
    msg = OccupancyGrid()
    msg.header.frame_id = meta.frame_id
    if stamp is not None:
        msg.header.stamp = stamp
    msg.info.map_load_time = msg.header.stamp
    msg.info.resolution = meta.resolution
    msg.info.height, msg.info.width = array.shape
    msg.info.origin = Pose()
    msg.info.origin.position.x = meta.origin_x
    msg.info.origin.position.y = meta.origin_y
    msg.info.origin.position.z = meta.origin_z
    msg.info.origin.orientation.w = 1.0
    msg.data = np.clip(array, -128, 127).astype(np.int8).ravel().tolist()
    return msg


# --------------------------------------------------------------------------- point clouds

_FIELD_DTYPES = {
    PointField.INT8: "i1", PointField.UINT8: "u1", PointField.INT16: "i2", PointField.UINT16: "u2",
    PointField.INT32: "i4", PointField.UINT32: "u4", PointField.FLOAT32: "f4", PointField.FLOAT64: "f8",
}


def cloud_to_array(msg, fields=("x", "y", "z"), dtype=np.float64):
    """PointCloud2 -> (N, len(fields)) array of the named fields, N = width x height."""
    by_name = {f.name: f for f in msg.fields}
    missing = [name for name in fields if name not in by_name]
    if missing:
        raise ConversionError(
            f"point cloud has no field {', '.join(missing)} (fields: {', '.join(by_name) or 'none'})")
    n_points = int(msg.width) * int(msg.height)
    point_step, row_step = int(msg.point_step), int(msg.row_step)
    if n_points and point_step <= 0:
        raise ConversionError(f"point cloud point_step must be positive, got {point_step}")
    if msg.height and row_step < point_step * int(msg.width):
        raise ConversionError(
            f"point cloud row_step {row_step} is smaller than width x point_step = {int(msg.width) * point_step}")
    if len(msg.data) != row_step * int(msg.height):
        raise ConversionError(
            f"point cloud data length {len(msg.data)} does not equal row_step x height = "
            f"{row_step} x {int(msg.height)} = {row_step * int(msg.height)}")
    if n_points == 0:
        return np.empty((0, len(fields)), dtype=dtype)
    endian = ">" if msg.is_bigendian else "<"
    columns = []
    for name in fields:
        field = by_name[name]
        if field.datatype not in _FIELD_DTYPES:
            raise ConversionError(f"point cloud field {name} has unknown datatype {field.datatype}")
        if field.count != 1:
            raise ConversionError(f"point cloud field {name} has count {field.count}; only scalar fields are supported")
        item = np.dtype(endian + _FIELD_DTYPES[field.datatype])
        if field.offset + item.itemsize > point_step:
            raise ConversionError(
                f"point cloud field {name} (offset {field.offset}, {item.itemsize} bytes) lies outside point_step {point_step}")
        columns.append((field.offset, item))
    raw = np.frombuffer(bytes(msg.data), dtype=np.uint8).reshape(int(msg.height), row_step)
    raw = raw[:, :point_step * int(msg.width)].reshape(n_points, point_step)
    out = np.empty((n_points, len(fields)), dtype=dtype)
    for i, (offset, item) in enumerate(columns):
        out[:, i] = raw[:, offset:offset + item.itemsize].copy().view(item).ravel()
    return out


def array_to_cloud(points, fields=("x", "y", "z"), header=None):
    """(N, k) array -> unorganised PointCloud2 (height 1) with k float32 fields."""
    points = np.asarray(points, dtype=np.float32)
    if points.ndim != 2 or points.shape[1] != len(fields):
        raise ConversionError(
            f"points must have shape (N, {len(fields)}) for fields {tuple(fields)}, got {points.shape}")
    msg = PointCloud2()
    msg.header = header if header is not None else Header()
    msg.height, msg.width = 1, points.shape[0]
    msg.fields = [PointField(name=name, offset=4 * i, datatype=PointField.FLOAT32, count=1)
                  for i, name in enumerate(fields)]
    msg.is_bigendian = False
    msg.point_step = 4 * len(fields)
    msg.row_step = msg.point_step * msg.width
    msg.is_dense = bool(np.isfinite(points).all())
    msg.data = np.ascontiguousarray(points, dtype="<f4").tobytes()
    return msg


# --------------------------------------------------------------------------- images

_CHANNELS = {"bgr8": 3, "rgb8": 3, "mono8": 1, "bgra8": 4, "rgba8": 4}
_TARGETS = ("bgr8", "rgb8", "mono8")  # what image_to_array converts to


def image_to_array(msg, desired_encoding="passthrough"):
    """Image (bgr8, rgb8, mono8, bgra8, rgba8) -> uint8 array (H, W, channels) or (H, W).

    ``desired_encoding`` 'passthrough' keeps the channels as they are; 'bgr8', 'rgb8' or 'mono8'
    converts (alpha dropped, colour to mono by the ITU-R BT.601 luma weights).
    """
    encoding = msg.encoding
    if encoding not in _CHANNELS:
        raise ConversionError(
            f"image encoding '{encoding}' is not supported (supported: {', '.join(_CHANNELS)})")
    if desired_encoding != "passthrough" and desired_encoding not in _TARGETS:
        raise ConversionError(
            f"desired encoding '{desired_encoding}' is not supported (supported: passthrough, {', '.join(_TARGETS)})")
    channels = _CHANNELS[encoding]
    height, width, step = int(msg.height), int(msg.width), int(msg.step)
    if width == 0 or height == 0:
        raise ConversionError(f"image is empty: width {width}, height {height} (both must be > 0)")
    if step < width * channels:
        raise ConversionError(
            f"image step {step} is smaller than width x channels = {width} x {channels} for {encoding}")
    if len(msg.data) != step * height:
        raise ConversionError(
            f"image data length {len(msg.data)} does not equal step x height = {step} x {height} = {step * height}")
    raw = np.frombuffer(bytes(msg.data), dtype=np.uint8).reshape(height, step)[:, :width * channels]
    array = raw.reshape(height, width, channels) if channels > 1 else raw.reshape(height, width)
    target = encoding if desired_encoding == "passthrough" else desired_encoding
    return _convert_channels(array, encoding, target)


def _convert_channels(array, source, target):
    if source == target:
        return np.ascontiguousarray(array)
    if source in ("bgra8", "rgba8"):  # drop alpha, then as its colour order
        array, source = array[..., :3], source[:3] + "8"
        if source == target:
            return np.ascontiguousarray(array)
    if target == "mono8":
        rgb = array[..., ::-1] if source == "bgr8" else array
        luma = rgb.astype(np.float32) @ np.array([0.299, 0.587, 0.114], dtype=np.float32)
        return np.clip(np.rint(luma), 0, 255).astype(np.uint8)
    if source == "mono8":
        return np.repeat(array[..., None], 3, axis=2)
    return np.ascontiguousarray(array[..., ::-1])  # bgr8 <-> rgb8


def array_to_image(array, encoding, header=None):
    """uint8 array (H, W, 3) for bgr8/rgb8, (H, W, 4) for bgra8/rgba8 or (H, W) for mono8 -> Image."""
    if encoding not in _CHANNELS:
        raise ConversionError(
            f"image encoding '{encoding}' is not supported (supported: {', '.join(_CHANNELS)})")
    array = np.asarray(array)
    if array.dtype != np.uint8:
        raise ConversionError(f"image array must be uint8, got {array.dtype}")
    channels = _CHANNELS[encoding]
    expected_ndim = 3 if channels > 1 else 2
    if array.ndim != expected_ndim or (channels > 1 and array.shape[2] != channels):
        raise ConversionError(f"image array of shape {array.shape} does not fit encoding {encoding}")
    msg = Image()
    msg.header = header if header is not None else Header()
    msg.height, msg.width = array.shape[:2]
    msg.encoding = encoding
    msg.is_bigendian = 0
    msg.step = msg.width * channels
    msg.data = np.ascontiguousarray(array).tobytes()
    return msg


# --------------------------------------------------------------------------- people tracks

def tracks_to_msg(ids, state, covariance, hits, unseen, header):
    """Arrays of the tracker (ids (n,), state (n, 4) x y vx vy, covariance (n, 4, 4), hits,
    unseen s) -> safety_pipeline/Tracks."""
    # Imported here, not at the top: modules that only need the standard conversions keep working
    # in a workspace built before these messages existed.
    from safety_pipeline.msg import Track, Tracks
    msg = Tracks(header=header)
    for i, (x, y, vx, vy), P, h, u in zip(ids, np.asarray(state, float), np.asarray(covariance, float), hits, unseen):
        track = Track(id=int(i), hits=int(h), last_seen=float(u), covariance=P.ravel().tolist())
        track.position.x, track.position.y = float(x), float(y)
        track.velocity.x, track.velocity.y = float(vx), float(vy)
        msg.tracks.append(track)
    return msg


def msg_to_tracks(msg):
    """safety_pipeline/Tracks -> (ids (n,), state (n, 4) x y vx vy, covariance (n, 4, 4)); a
    non-finite value or a covariance that is not 16 numbers raises ConversionError."""
    n = len(msg.tracks)
    ids = np.array([t.id for t in msg.tracks], dtype=np.int64)
    state = np.array([(t.position.x, t.position.y, t.velocity.x, t.velocity.y) for t in msg.tracks],
                     dtype=float).reshape(n, 4)
    bad = [t.id for t in msg.tracks if len(t.covariance) != 16]
    if bad:
        raise ConversionError(f"track {bad[0]}: covariance must have 16 values")
    covariance = np.array([t.covariance for t in msg.tracks], dtype=float).reshape(n, 4, 4)
    finite = np.isfinite(state).all(axis=1) & np.isfinite(covariance).all(axis=(1, 2))
    if not finite.all():
        raise ConversionError(f"track {ids[~finite][0]}: position, velocity or covariance is not finite")
    return ids, state, covariance
