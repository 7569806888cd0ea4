import math

import numpy as np
import pytest
import rosbag
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import Image, PointCloud2, PointField
from std_msgs.msg import Header

from safety_pipeline import conversions
from safety_pipeline.conversions import ConversionError, GridMeta


def make_grid(width=4, height=3, resolution=0.5, origin=(-1.0, 2.0)):
    msg = OccupancyGrid()
    msg.header.frame_id = "map"
    msg.info.width, msg.info.height, msg.info.resolution = width, height, resolution
    msg.info.origin.position.x, msg.info.origin.position.y = origin
    msg.info.origin.orientation.w = 1.0
    msg.data = [(i * 7) % 101 if i % 5 else -1 for i in range(width * height)]
    return msg


# ------------------------------------------------------------------ grids

def test_grid_index_convention_row_is_y_column_is_x():
    msg = make_grid(width=4, height=3)
    msg.data = [0] * 12
    msg.data[1 * 4 + 2] = 100  # row 1, column 2
    array, meta = conversions.grid_to_array(msg)
    assert array.shape == (3, 4) and array.dtype == np.int8
    assert array[1, 2] == 100
    x, y = meta.cell_centers(1, 2)
    assert (x, y) == pytest.approx((-1.0 + 2.5 * 0.5, 2.0 + 1.5 * 0.5))
    assert meta.world_to_cell(x, y) == (1, 2)
    assert meta.world_to_cell(-1.0, 2.0) == (0, 0)  # the origin is the corner of cell (0, 0)
    assert meta.world_to_cell(-1.01, 2.0) == (0, -1)


def test_grid_round_trip_keeps_data_and_geometry():
    msg = make_grid()
    array, meta = conversions.grid_to_array(msg)
    back = conversions.array_to_grid(array, meta)
    assert list(back.data) == list(msg.data)
    assert (back.info.width, back.info.height, back.info.resolution) == (4, 3, 0.5)
    assert (back.info.origin.position.x, back.info.origin.position.y) == (-1.0, 2.0)
    assert back.header.frame_id == "map"


def test_grid_accepts_bytes_data_and_zero_quaternion():
    msg = make_grid()
    msg.data = np.array(msg.data, dtype=np.int8).tobytes()
    msg.info.origin.orientation.w = 0.0  # unset Pose, as in the authors' bags
    array, _ = conversions.grid_to_array(msg)
    assert array[0, 0] == -1 and array.shape == (3, 4)


@pytest.mark.parametrize("mutate, message", [
    (lambda m: m.data.pop(), "data length 11 does not equal width x height = 4 x 3 = 12"),
    (lambda m: setattr(m.info, "resolution", 0.0), "resolution must be a positive"),
    (lambda m: setattr(m.info, "resolution", -0.5), "resolution must be a positive"),
    (lambda m: setattr(m.info, "resolution", float("nan")), "resolution must be a positive"),
    (lambda m: setattr(m.info.origin.position, "x", float("nan")), "origin position is not finite"),
    (lambda m: setattr(m.info.origin.position, "y", float("inf")), "origin position is not finite"),
    (lambda m: (setattr(m.info.origin.orientation, "z", math.sin(0.3)),
                setattr(m.info.origin.orientation, "w", math.cos(0.3))), "rotated"),
    (lambda m: setattr(m.info.origin.orientation, "w", 2.0), "not a unit quaternion"),
])
def test_malformed_grid_raises_naming_the_problem(mutate, message):
    msg = make_grid()
    mutate(msg)
    with pytest.raises(ConversionError, match=message):
        conversions.grid_to_array(msg)


def test_array_to_grid_rejects_bad_shape_and_resolution():
    with pytest.raises(ConversionError, match="must be 2-D"):
        conversions.array_to_grid(np.zeros(5), GridMeta(1.0, 0.0, 0.0))
    with pytest.raises(ConversionError, match="resolution"):
        conversions.array_to_grid(np.zeros((2, 2)), GridMeta(0.0, 0.0, 0.0))


def test_grid_from_shared_bag_round_trips(shared_bags):
    with rosbag.Bag(str(shared_bags / "Test1.bag")) as bag:
        msgs = [m for _, m, _ in bag.read_messages(topics=["/projected_map"])]
    msg = max(msgs, key=lambda m: m.info.width * m.info.height)
    array, meta = conversions.grid_to_array(msg)
    assert array.shape == (msg.info.height, msg.info.width)
    assert set(np.unique(array)) <= {0, 100}
    assert (array == 100).any()
    assert meta.resolution == pytest.approx(1.0) and meta.frame_id == msg.header.frame_id
    back = conversions.array_to_grid(array, meta, stamp=msg.header.stamp)
    assert list(back.data) == list(msg.data)
    assert back.header.stamp == msg.header.stamp
    assert (back.info.origin.position.x, back.info.origin.position.y) == (
        msg.info.origin.position.x, msg.info.origin.position.y)


# ------------------------------------------------------------------ point clouds

def test_cloud_round_trip_by_field_name():
    points = np.array([[1.0, 2.0, 3.0, 0.9], [-4.5, 0.25, 10.0, 0.5]])
    fields = ("x", "y", "z", "confidence")
    msg = conversions.array_to_cloud(points, fields, header=Header(frame_id="cam"))
    assert msg.width == 2 and msg.height == 1 and msg.point_step == 16 and msg.is_dense
    np.testing.assert_allclose(conversions.cloud_to_array(msg, fields), points, rtol=1e-6)
    np.testing.assert_allclose(conversions.cloud_to_array(msg, ("confidence", "x")), points[:, [3, 0]], rtol=1e-6)


def test_cloud_with_padding_mixed_types_big_endian_and_rows():
    # 2 x 2 organised cloud: x float64 at 0, padding, y float32 at 12, z int16 at 16; rows padded.
    dtype = np.dtype([("x", ">f8"), ("pad", "V4"), ("y", ">f4"), ("z", ">i2"), ("pad2", "V6")])
    data = np.zeros(4, dtype=dtype)
    data["x"], data["y"], data["z"] = [1, 2, 3, 4], [5, 6, 7, 8], [-1, -2, -3, -4]
    rows = data.reshape(2, 2).view(np.uint8).reshape(2, 48)
    rows = np.hstack([rows, np.zeros((2, 8), np.uint8)])  # row_step 56
    msg = PointCloud2(height=2, width=2, is_bigendian=True, point_step=24, row_step=56,
                      data=rows.tobytes(), fields=[
                          PointField("x", 0, PointField.FLOAT64, 1), PointField("y", 12, PointField.FLOAT32, 1),
                          PointField("z", 16, PointField.INT16, 1)])
    out = conversions.cloud_to_array(msg)
    np.testing.assert_array_equal(out, [[1, 5, -1], [2, 6, -2], [3, 7, -3], [4, 8, -4]])


def test_empty_cloud_gives_empty_array():
    msg = conversions.array_to_cloud(np.empty((0, 3)))
    assert conversions.cloud_to_array(msg).shape == (0, 3)


def test_cloud_keeps_nan_for_the_consumer_to_count():
    msg = conversions.array_to_cloud(np.array([[np.nan, 0, 1]]))
    assert not msg.is_dense
    assert np.isnan(conversions.cloud_to_array(msg)[0, 0])


@pytest.mark.parametrize("mutate, fields, message", [
    (lambda m: None, ("x", "y", "z", "confidence"), "no field confidence"),
    (lambda m: setattr(m, "data", m.data[:-1]), ("x", "y", "z"), "data length 23 does not equal row_step x height"),
    (lambda m: setattr(m, "row_step", 8), ("x", "y", "z"), "row_step 8 is smaller than"),
    (lambda m: setattr(m.fields[2], "datatype", 42), ("x", "y", "z"), "field z has unknown datatype 42"),
    (lambda m: setattr(m.fields[1], "offset", 10), ("x", "y", "z"), "field y .* outside point_step 12"),
    (lambda m: setattr(m.fields[0], "count", 3), ("x", "y", "z"), "field x has count 3"),
])
def test_malformed_cloud_raises_naming_the_problem(mutate, fields, message):
    msg = conversions.array_to_cloud(np.zeros((2, 3)))
    mutate(msg)
    with pytest.raises(ConversionError, match=message):
        conversions.cloud_to_array(msg, fields)


def test_array_to_cloud_rejects_wrong_shape():
    with pytest.raises(ConversionError, match=r"shape \(N, 4\)"):
        conversions.array_to_cloud(np.zeros((3, 3)), ("x", "y", "z", "confidence"))


# ------------------------------------------------------------------ images

@pytest.mark.parametrize("encoding, shape", [("bgr8", (5, 7, 3)), ("rgb8", (5, 7, 3)), ("mono8", (5, 7)),
                                             ("bgra8", (5, 7, 4)), ("rgba8", (5, 7, 4))])
def test_image_round_trip(encoding, shape):
    array = np.random.default_rng(1).integers(0, 256, size=shape, dtype=np.uint8)
    msg = conversions.array_to_image(array, encoding, header=Header(frame_id="cam"))
    assert msg.step == 7 * (shape[2] if len(shape) == 3 else 1)
    np.testing.assert_array_equal(conversions.image_to_array(msg), array)


def test_image_channel_conversions():
    bgr = np.zeros((2, 2, 3), np.uint8)
    bgr[..., 2] = 200  # red
    msg = conversions.array_to_image(bgr, "bgr8")
    rgb = conversions.image_to_array(msg, "rgb8")
    assert (rgb[..., 0] == 200).all() and (rgb[..., 2] == 0).all()
    mono = conversions.image_to_array(msg, "mono8")
    assert mono.shape == (2, 2) and (mono == round(0.299 * 200)).all()
    grey = conversions.image_to_array(conversions.array_to_image(mono, "mono8"), "bgr8")
    assert grey.shape == (2, 2, 3) and (grey == mono[..., None]).all()


@pytest.mark.parametrize("encoding, colour", [("bgra8", [10, 20, 30]), ("rgba8", [30, 20, 10])])
def test_four_channel_images_drop_alpha(encoding, colour):
    """ZED cameras publish bgra8 (and rgba8): the alpha channel goes, the colour order is kept."""
    pixels = np.array([[colour + [255], colour + [0]]], np.uint8)  # 1 x 2, blue 10 green 20 red 30
    padded = np.hstack([pixels.reshape(1, 8), np.zeros((1, 4), np.uint8)])
    msg = Image(height=1, width=2, encoding=encoding, step=12, data=padded.tobytes())
    np.testing.assert_array_equal(conversions.image_to_array(msg, "bgr8"), [[[10, 20, 30]] * 2])
    np.testing.assert_array_equal(conversions.image_to_array(msg, "rgb8"), [[[30, 20, 10]] * 2])
    luma = round(0.299 * 30 + 0.587 * 20 + 0.114 * 10)
    np.testing.assert_array_equal(conversions.image_to_array(msg, "mono8"), [[luma] * 2])
    np.testing.assert_array_equal(conversions.image_to_array(msg), pixels)


def test_image_with_row_padding():
    array = np.arange(2 * 3, dtype=np.uint8).reshape(2, 3)
    padded = np.hstack([array, np.full((2, 5), 255, np.uint8)])
    msg = Image(height=2, width=3, encoding="mono8", step=8, data=padded.tobytes())
    np.testing.assert_array_equal(conversions.image_to_array(msg), array)


@pytest.mark.parametrize("mutate, message", [
    (lambda m: setattr(m, "encoding", "16UC1"), "encoding '16UC1' is not supported"),
    (lambda m: setattr(m, "step", 5), "step 5 is smaller than width x channels = 2 x 3"),
    (lambda m: setattr(m, "data", m.data[:-1]), "data length 11 does not equal step x height = 6 x 2"),
    (lambda m: setattr(m, "height", 3), "data length 12 does not equal step x height = 6 x 3"),
    (lambda m: (setattr(m, "height", 0), setattr(m, "width", 0), setattr(m, "step", 0), setattr(m, "data", b"")),
     "image is empty: width 0, height 0"),
    (lambda m: setattr(m, "width", 0), "image is empty: width 0, height 2"),
])
def test_malformed_image_raises_naming_the_problem(mutate, message):
    msg = conversions.array_to_image(np.zeros((2, 2, 3), np.uint8), "bgr8")
    mutate(msg)
    with pytest.raises(ConversionError, match=message):
        conversions.image_to_array(msg)


def test_array_to_image_rejects_bad_arrays():
    with pytest.raises(ConversionError, match="must be uint8"):
        conversions.array_to_image(np.zeros((2, 2, 3), np.float32), "bgr8")
    with pytest.raises(ConversionError, match="does not fit encoding mono8"):
        conversions.array_to_image(np.zeros((2, 2, 3), np.uint8), "mono8")
    with pytest.raises(ConversionError, match="desired encoding 'bgr16'"):
        conversions.image_to_array(conversions.array_to_image(np.zeros((2, 2), np.uint8), "mono8"), "bgr16")
