"""YOLOv8 and YOLOv5 ONNX outputs in their real layouts (``[1, 84, 8400]`` and ``[1, 25200, 85]`` at
640, and dynamic axes): the layout read from the output shape, and hand-made head outputs with
known boxes decoded through onnxruntime, the letterbox, the class filter and NMS back to the
pixels of non-square images; and ~classes the model lacks."""
import re
import sys
import types

import numpy as np
import pytest

from safety_pipeline.core.detection import (DetectorError, YOLO_LAYOUTS, decode_yolov5, decode_yolov8, make_detector,
                                            yolo_layout)

from onnx_models import yolo_model

COCO_NAMES = str({k: "person" if k == 0 else f"class{k}" for k in range(80)})
PERSON, CAR = 0, 2


@pytest.mark.parametrize("shape, class_count, layout", [
    ([1, 84, 8400], None, "yolov8"),
    ([1, 84, 8400], 80, "yolov8"),
    ([1, 25200, 85], None, "yolov5"),
    ([1, 25200, 85], 80, "yolov5"),
    (["batch", 84, "anchors"], None, "yolov8"),    # dynamic axes: the fixed axis holds the channels
    (["batch", "anchors", 85], 80, "yolov5"),
    ([None, 6, None], 2, "yolov8"),
    ([1, 7, 6], 3, "yolov8"),                      # fewer anchors than channels: the class count decides
    ([1, 6300, 7], None, "yolov5"),
])
def test_the_layout_follows_the_output_shape(shape, class_count, layout):
    assert yolo_layout(shape, class_count) == layout


@pytest.mark.parametrize("shape, class_count", [
    ([1, 8400, 84], 80),               # a transposed YOLOv8 output: neither 4 + 80 rows nor 5 + 80 columns
    ([1, 84, 8400], 3),
    ([1, 4, 8400], None),              # a box but no class score
    ([1, "batch", "anchors"], None),   # no fixed channel axis
    ([1, 84], None),
    ([1, 90, 90], None),               # no longer axis for the anchors
])
def test_a_shape_that_fits_no_layout_is_named_with_the_layouts_accepted(shape, class_count):
    with pytest.raises(DetectorError) as raised:
        yolo_layout(shape, class_count)
    message = str(raised.value)
    assert f"output shape {shape} fits no YOLO layout" in message
    assert all(layout in message for layout in YOLO_LAYOUTS.values())
    assert (f"for {class_count} classes" in message) == (class_count is not None)


def yolov8_output(anchors=8400, classes=80, seed=0):
    """``(4 + classes, anchors)``: boxes anywhere in a 640 input, every class score below 0.2."""
    rng = np.random.default_rng(seed)
    boxes = np.vstack([rng.uniform(0, 640, (2, anchors)), rng.uniform(4, 60, (2, anchors))])
    return np.vstack([boxes, rng.uniform(0, 0.2, (classes, anchors))]).astype(np.float32)


def yolov5_output(anchors=25200, classes=80, seed=0):
    """``(anchors, 5 + classes)``: boxes anywhere in a 640 input, class scores up to 1 but
    objectness below 0.1, so that no product reaches 0.1."""
    rng = np.random.default_rng(seed)
    boxes = np.hstack([rng.uniform(0, 640, (anchors, 2)), rng.uniform(4, 60, (anchors, 2))])
    return np.hstack([boxes, rng.uniform(0, 0.1, (anchors, 1)), rng.uniform(0, 1, (anchors, classes))]).astype(np.float32)


def set_v8(output, anchor, box, scores):
    output[:4, anchor] = box
    output[4:, anchor] = 0.0
    for cls, score in scores.items():
        output[4 + cls, anchor] = score


def set_v5(output, anchor, box, objectness, scores):
    output[anchor, :4] = box
    output[anchor, 4] = objectness
    output[anchor, 5:] = 0.0
    for cls, score in scores.items():
        output[anchor, 5 + cls] = score


def test_yolov8_640_export_on_a_480x640_image(tmp_path):
    """640 wide, 480 high: letterboxed at scale 1 with 80 rows of padding on top."""
    output = yolov8_output()
    set_v8(output, 100, (100, 200, 20, 40), {PERSON: 0.9})    # -> (90, 100, 110, 140) in the image
    set_v8(output, 101, (102, 201, 20, 40), {PERSON: 0.7})    # the same person again: suppressed
    set_v8(output, 5000, (500, 400, 30, 60), {PERSON: 0.6})   # -> (485, 290, 515, 350)
    set_v8(output, 7000, (300, 300, 50, 30), {PERSON: 0.05, CAR: 0.95})
    path = yolo_model(tmp_path / "yolov8.onnx", output, COCO_NAMES, input_shape=(1, 3, 640, 640))
    image = np.zeros((480, 640, 3), np.uint8)
    detector = make_detector("onnx", str(path), confidence=0.25, iou_thresh=0.45, classes=[PERSON])
    assert detector.layout == "yolov8" and detector.img_size == 640
    boxes = detector.detect([image])[0]
    np.testing.assert_allclose(boxes.xyxy, [[90, 100, 110, 140], [485, 290, 515, 350]], atol=1e-3)
    np.testing.assert_allclose(boxes.scores, [0.9, 0.6], atol=1e-6)
    assert boxes.classes.tolist() == [PERSON, PERSON]
    every = make_detector("onnx", str(path), confidence=0.25, iou_thresh=0.45, classes=None).detect([image])[0]
    assert every.classes.tolist() == [CAR, PERSON, PERSON]
    np.testing.assert_allclose(every.xyxy[0], [275, 205, 325, 235], atol=1e-3)
    assert len(decode_yolov8(output, 0.25, [PERSON])) == 3  # the duplicate goes in NMS, not in the decoding


def test_yolov5_640_export_on_a_720x1280_image_scores_objectness_times_class(tmp_path):
    """1280 wide, 720 high: letterboxed at scale 0.5 into 640 x 360 with 140 rows of padding on top."""
    output = yolov5_output()
    set_v5(output, 10, (320, 300, 40, 80), 0.9, {PERSON: 0.8})       # 0.72 -> (600, 240, 680, 400)
    set_v5(output, 11, (322, 302, 40, 80), 0.8, {PERSON: 0.7})       # the same person again: suppressed
    set_v5(output, 20000, (100, 450, 20, 40), 0.95, {PERSON: 0.5})   # 0.475 -> (180, 580, 220, 660)
    set_v5(output, 15000, (500, 200, 60, 30), 0.9, {CAR: 0.9})       # a car
    set_v5(output, 16000, (200, 250, 20, 40), 0.2, {PERSON: 0.99})   # sure of its class, not of an object: 0.198
    path = yolo_model(tmp_path / "yolov5.onnx", output, COCO_NAMES, input_shape=(1, 3, 640, 640))
    image = np.zeros((720, 1280, 3), np.uint8)
    detector = make_detector("onnx", str(path), confidence=0.25, iou_thresh=0.45, classes=[PERSON])
    assert detector.layout == "yolov5"
    boxes = detector.detect([image])[0]
    np.testing.assert_allclose(boxes.xyxy, [[600, 240, 680, 400], [180, 580, 220, 660]], atol=1e-3)
    np.testing.assert_allclose(boxes.scores, [0.72, 0.475], atol=1e-6)
    assert boxes.classes.tolist() == [PERSON, PERSON]
    every = make_detector("onnx", str(path), confidence=0.25, iou_thresh=0.45, classes=None).detect([image])[0]
    assert every.classes.tolist() == [CAR, PERSON, PERSON]
    np.testing.assert_allclose(every.scores[0], 0.81, atol=1e-6)
    # Below the threshold it was dropped at, the low-objectness anchor comes back at its product.
    low = make_detector("onnx", str(path), confidence=0.15, iou_thresh=0.45, classes=[PERSON]).detect([image])[0]
    np.testing.assert_allclose(low.scores, [0.72, 0.475, 0.198], atol=1e-6)
    np.testing.assert_allclose(low.xyxy[2], [380, 180, 420, 260], atol=1e-3)
    decoded = decode_yolov5(output, 0.15, [PERSON])
    assert len(decoded) == 4 and decoded.scores.max() == pytest.approx(0.72)


@pytest.mark.parametrize("layout", ["yolov8", "yolov5"])
def test_dynamic_axes_take_any_anchors_and_classes_and_the_stereo_batch(tmp_path, layout):
    """Dynamic batch, input size and anchors, 2 classes; run at img_size 320 on a 240 x 320 pair
    (scale 1, 40 rows of padding on top)."""
    anchors, names = 1000, "{0: 'person', 1: 'car'}"
    if layout == "yolov8":
        output = yolov8_output(anchors, classes=2)
        set_v8(output, 3, (160, 100, 10, 20), {PERSON: 0.8})
        set_v8(output, 4, (60, 200, 10, 20), {1: 0.9})
        output_shape = ["batch", 6, "anchors"]
    else:
        output = yolov5_output(anchors, classes=2)
        set_v5(output, 3, (160, 100, 10, 20), 1.0, {PERSON: 0.8})
        set_v5(output, 4, (60, 200, 10, 20), 1.0, {1: 0.9})
        output_shape = ["batch", "anchors", 7]
    path = yolo_model(tmp_path / f"{layout}_dynamic.onnx", output, names,
                      input_shape=("batch", 3, "height", "width"), output_shape=output_shape)
    detector = make_detector("onnx", str(path), confidence=0.25, img_size=320, classes=[PERSON])
    assert detector.layout == layout and detector.img_size == 320
    pair = [np.zeros((240, 320, 3), np.uint8), np.zeros((240, 320, 3), np.uint8)]
    results = detector.detect(pair)  # one batch of two
    assert len(results) == 2
    for boxes in results:
        np.testing.assert_allclose(boxes.xyxy, [[155, 50, 165, 70]], atol=1e-3)
        np.testing.assert_allclose(boxes.scores, [0.8], atol=1e-6)


def test_an_onnx_model_whose_output_fits_no_layout_fails_at_start_up(tmp_path):
    transposed = yolov8_output().T  # [1, 8400, 84] with 80 class names
    path = yolo_model(tmp_path / "transposed.onnx", transposed, COCO_NAMES, input_shape=(1, 3, 640, 640))
    with pytest.raises(DetectorError) as raised:
        make_detector("onnx", str(path))
    message = str(raised.value)
    assert str(path) in message and "output output0" in message
    assert "output shape [1, 8400, 84] fits no YOLO layout for 80 classes" in message
    assert "[batch, 4 + classes, anchors]" in message and "[batch, anchors, 5 + classes]" in message


def test_the_class_filter_keeps_an_anchor_whose_best_class_is_kept(tmp_path):
    """As in ultralytics: an anchor more car than person is a car, dropped by classes=[PERSON], even
    with a person score above the confidence."""
    output = yolov8_output()
    set_v8(output, 100, (100, 200, 20, 40), {PERSON: 0.5, CAR: 0.8})
    set_v8(output, 200, (300, 200, 20, 40), {PERSON: 0.8, CAR: 0.5})
    path = yolo_model(tmp_path / "yolov8.onnx", output, COCO_NAMES, input_shape=(1, 3, 640, 640))
    image = np.zeros((480, 640, 3), np.uint8)
    people = make_detector("onnx", str(path), confidence=0.25, classes=[PERSON]).detect([image])[0]
    np.testing.assert_allclose(people.xyxy, [[290, 100, 310, 140]], atol=1e-3)
    assert people.classes.tolist() == [PERSON] and people.scores.tolist() == [pytest.approx(0.8)]
    every = make_detector("onnx", str(path), confidence=0.25, classes=None).detect([image])[0]
    assert every.classes.tolist() == [CAR, PERSON]


def test_nms_sees_the_whole_boxes_before_they_are_clipped_to_the_image(tmp_path):
    """On a 640 x 480 image (80 rows of padding on top) two boxes reaching above the image: 200 and
    50 high, they overlap by IoU 0.25 and both stay (as in ultralytics), although clipped to the
    image both are (90, 0, 110, 50)."""
    output = yolov8_output()
    set_v8(output, 100, (100, 30, 20, 200), {PERSON: 0.9})   # input rows -70 to 130 -> image -150 to 50
    set_v8(output, 101, (100, 105, 20, 50), {PERSON: 0.8})   # input rows 80 to 130 -> image 0 to 50
    path = yolo_model(tmp_path / "yolov8.onnx", output, COCO_NAMES, input_shape=(1, 3, 640, 640))
    detector = make_detector("onnx", str(path), confidence=0.25, iou_thresh=0.45)
    boxes = detector.detect([np.zeros((480, 640, 3), np.uint8)])[0]
    np.testing.assert_allclose(boxes.xyxy, [[90, 0, 110, 50], [90, 0, 110, 50]], atol=1e-3)
    np.testing.assert_allclose(boxes.scores, [0.9, 0.8], atol=1e-6)


@pytest.mark.parametrize("names, count, classes, known", [
    ("{0: 'person'}", 1, [5], "0 person"),
    ("{0: 'person', 1: 'car'}", 2, [0, 3, 2], "0 person, 1 car"),
    ("", 2, [0, 3, 2], "ids 0 to 1 (no names in the file)"),
])
def test_classes_the_onnx_model_lacks_fail_at_start_up_naming_its_classes(tmp_path, names, count, classes, known):
    path = yolo_model(tmp_path / "model.onnx", yolov8_output(anchors=100, classes=count), names)
    missing = ", ".join(str(c) for c in sorted(classes) if c >= count)
    with pytest.raises(DetectorError) as raised:
        make_detector("onnx", str(path), classes=classes)
    assert str(raised.value) == (f"weights file {path}: classes {classes} asked for, but the model has no class "
                                 f"{missing}; its classes: {known}")
    assert make_detector("onnx", str(path), classes=[0]).classes == [0]


def test_classes_an_ultralytics_model_lacks_fail_at_start_up(tmp_path, monkeypatch):
    """The ultralytics backend checks ~classes against the checkpoint's names (ultralytics stubbed
    here: the main venv has none)."""
    class YOLO:
        names = {0: "person"}

        def __init__(self, weights):
            pass
    monkeypatch.setitem(sys.modules, "ultralytics", types.SimpleNamespace(YOLO=YOLO))
    weights = tmp_path / "best.pt"
    weights.write_bytes(b"checkpoint")
    with pytest.raises(DetectorError, match=rf"^weights file {re.escape(str(weights))}: classes \[5\] asked for, but "
                                            rf"the model has no class 5; its classes: 0 person$"):
        make_detector("ultralytics", str(weights), classes=[5])
    assert make_detector("ultralytics", str(weights), classes=[0]).names == ["person"]
