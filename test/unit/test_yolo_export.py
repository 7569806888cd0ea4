"""Real YOLOv8 networks through the onnx backend, against ultralytics' own predict.

``scripts/export_yolo`` (the tools venv .venv-yolo, where ultralytics lives) builds a seeded
``yolov8n.yaml``, calibrates its random network on the test image (so that its scores and boxes vary
with the image: ``export_yolo.calibrate``), exports it to ONNX with static 640 or dynamic axes and
runs ultralytics' predict on the export. The onnx backend must find the same detections on the same
non-square image (640 x 480, and 800 x 450, which the static model letterboxes at scale 0.8): the
same classes and scores, the boxes within COORDINATE_TOLERANCE pixels. The same comparison fails
when the letterbox pad or the letterboxed image is a pixel off (tested here), and with a class
filter applied before the best class or NMS after clipping. A saved checkpoint of the network is
classified as ultralytics and exports too.
"""
import json
import os
import re
import shutil
import subprocess

import cv2
import numpy as np
import onnx
import pytest
from onnx import helper

from safety_pipeline.core import detection
from safety_pipeline.core.detection import DetectorError, backend_of_weights, make_detector

from conftest import REPO

TOOL = REPO / "scripts" / "export_yolo"
TOOLS_PYTHON = REPO / ".venv-yolo" / "bin" / "python"
CONFIDENCE, IOU, CLASSES = 0.01, 0.5, [0, 2]  # about a dozen boxes of the calibrated network; NMS drops a few
SIZES = {"640x480": (640, 480), "800x450": (800, 450)}
COORDINATE_TOLERANCE = 0.01  # px: both run the same ONNX in onnxruntime 1.32 on the same input
EXPORT_TIMEOUT = 300  # s


@pytest.fixture(scope="module")
def tools_venv():
    if not os.access(TOOLS_PYTHON, os.X_OK):
        message = f"the tools venv {TOOLS_PYTHON.parent.parent} is missing: run make setup"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)


def export_yolo(*args):
    """scripts/export_yolo's output lines; the test fails with its error output when it fails."""
    run = subprocess.run([str(TOOL), *map(str, args)], capture_output=True, text=True, timeout=EXPORT_TIMEOUT)
    assert run.returncode == 0, f"export_yolo {' '.join(map(str, args))} failed:\n{run.stderr[-3000:]}"
    return run.stdout.splitlines()


def scene(width, height, seed):
    """A seeded image: a colour gradient under 25 filled rectangles."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:height, 0:width]
    image = np.stack([x * 255 // width, y * 255 // height, np.full_like(x, 90)], axis=-1).astype(np.uint8)
    for _ in range(25):
        x0, y0 = int(rng.integers(0, width)), int(rng.integers(0, height))
        corner = (x0 + int(rng.integers(10, 120)), y0 + int(rng.integers(20, 160)))
        cv2.rectangle(image, (x0, y0), corner, tuple(int(c) for c in rng.integers(0, 256, 3)), -1)
    return image


@pytest.fixture(scope="module")
def exported(tools_venv, tmp_path_factory):
    """``get(size, dynamic)``: (image, ONNX path, ultralytics' detections, export_yolo's output) of a
    yolov8n calibrated on the image of ``size`` (a key of SIZES), exported once per module."""
    folder, done = tmp_path_factory.mktemp("yolo"), {}

    def get(size, dynamic):
        if (size, dynamic) not in done:
            image_path = folder / f"{size}.png"
            cv2.imwrite(str(image_path), scene(*SIZES[size], seed=list(SIZES).index(size)))
            name = f"yolov8n_{size}_{'dynamic' if dynamic else 'static'}"
            onnx_path, reference = folder / f"{name}.onnx", folder / f"{name}.json"
            lines = export_yolo("yolov8n.yaml", "--seed", 0, "--out", onnx_path, *(["--dynamic"] if dynamic else []),
                                "--calibrate", image_path, "--predict", image_path, "--json", reference,
                                "--conf", CONFIDENCE, "--iou", IOU, "--classes", *CLASSES,
                                *([] if dynamic else ["--save-pt", folder / f"{name}.pt"]))
            done[size, dynamic] = (cv2.imread(str(image_path)), onnx_path, json.loads(reference.read_text()), lines)
        return done[size, dynamic]
    return get


def mismatch(boxes, reference):
    """Why ``boxes`` (Boxes) are not ultralytics' ``reference`` detections; "" when they are."""
    if boxes.classes.tolist() != reference["classes"]:
        return f"classes {boxes.classes.tolist()} != ultralytics' {reference['classes']}"
    if not np.allclose(boxes.scores, reference["scores"], rtol=1e-5, atol=0):
        return f"scores {boxes.scores.tolist()} != ultralytics' {reference['scores']}"
    error = np.abs(boxes.xyxy - np.asarray(reference["xyxy"]).reshape(-1, 4)).max(initial=0.0)
    return f"boxes up to {error:.3g} px from ultralytics'" if error > COORDINATE_TOLERANCE else ""


@pytest.mark.parametrize("dynamic", [False, True], ids=["static", "dynamic"])
@pytest.mark.parametrize("size", SIZES)
def test_the_onnx_backend_finds_ultralytics_detections_on_a_real_yolov8(exported, size, dynamic):
    image, path, reference, lines = exported(size, dynamic)
    shape = ["batch", 84, "anchors"] if dynamic else [1, 84, 8400]
    assert lines[-2] == f"{path}: output0 {shape}"
    assert (reference["width"], reference["height"]) == SIZES[size]
    detector = make_detector("onnx", str(path), confidence=CONFIDENCE, iou_thresh=IOU, classes=CLASSES)
    assert detector.layout == "yolov8" and detector.img_size == 640 and detector.batch == (None if dynamic else 1)
    assert detector.names == [str(i) for i in range(80)]  # the export's names: a config names its classes by id
    boxes = detector.detect([image])[0]
    assert 3 <= len(boxes) <= 30, f"{len(boxes)} boxes: the calibrated network should give a handful"
    assert mismatch(boxes, reference) == ""
    h, w = image.shape[:2]
    assert np.all(boxes.xyxy >= 0) and np.all(boxes.xyxy[:, [0, 2]] <= w) and np.all(boxes.xyxy[:, [1, 3]] <= h)
    # the comparison covers the class filter and NMS: without them there are more boxes
    every = make_detector("onnx", str(path), confidence=CONFIDENCE, iou_thresh=IOU).detect([image])[0]
    assert set(every.classes.tolist()) - set(CLASSES)
    unsuppressed = make_detector("onnx", str(path), confidence=CONFIDENCE, iou_thresh=1.0, classes=CLASSES)
    assert len(unsuppressed.detect([image])[0]) > len(boxes)


def shifted_pad(monkeypatch, dx):
    """Make the onnx backend map its boxes back with a letterbox pad ``dx`` pixels off."""
    letterbox = detection.letterbox

    def wrong(image, size):
        out, scale, (pad_x, pad_y) = letterbox(image, size)
        return out, scale, (pad_x + dx, pad_y)
    monkeypatch.setattr(detection, "letterbox", wrong)


def shifted_image(monkeypatch, dx):
    """Make the onnx backend feed the network its letterboxed image ``dx`` pixels off."""
    letterbox = detection.letterbox

    def wrong(image, size):
        out, scale, pad = letterbox(image, size)
        return np.roll(out, dx, axis=1), scale, pad
    monkeypatch.setattr(detection, "letterbox", wrong)


@pytest.mark.parametrize("fault, expected", [
    (shifted_pad, "boxes up to 1.25 px from ultralytics'"),  # 1 px in the letterbox, at scale 0.8
    (shifted_image, ""),                                      # other detections
])
def test_the_comparison_fails_when_the_letterbox_is_a_pixel_off(exported, monkeypatch, fault, expected):
    image, path, reference, _ = exported("800x450", False)
    fault(monkeypatch, 1)
    boxes = make_detector("onnx", str(path), confidence=CONFIDENCE, iou_thresh=IOU, classes=CLASSES).detect([image])[0]
    found = mismatch(boxes, reference)
    assert found and found.startswith(expected), found


def test_the_real_network_errors_at_start_up_on_classes_it_lacks_and_a_transposed_output(exported, tmp_path):
    _, path, _, _ = exported("640x480", False)
    with pytest.raises(DetectorError, match=r"classes \[0, 80\] asked for, but the model has no class 80; "
                                            r"its classes: 0 0, 1 1, .*, 79 79$"):
        make_detector("onnx", str(path), classes=[0, 80])
    model = onnx.load(str(path))
    model.graph.node.append(helper.make_node("Transpose", ["output0"], ["transposed"], perm=[0, 2, 1]))
    model.graph.output[0].CopyFrom(helper.make_tensor_value_info("transposed", onnx.TensorProto.FLOAT, [1, 8400, 84]))
    transposed = tmp_path / "transposed.onnx"
    onnx.save(model, str(transposed))
    with pytest.raises(DetectorError, match=r"output transposed: output shape \[1, 8400, 84\] fits no YOLO layout "
                                            r"for 80 classes"):
        make_detector("onnx", str(transposed))


def test_a_saved_checkpoint_is_ultralytics_and_exports(exported, tmp_path):
    _, path, _, _ = exported("640x480", False)
    checkpoint = path.with_suffix(".pt")
    assert backend_of_weights(str(checkpoint)) == "ultralytics"
    command = re.escape(f"scripts/export_yolo {checkpoint} --out {path}")
    with pytest.raises(DetectorError, match=rf"backend ultralytics needs the ultralytics package, which is not "
                                            rf"installed: .*{command}"):
        make_detector("ultralytics", str(checkpoint))  # ultralytics lives in the tools venv only
    out = tmp_path / "from_checkpoint.onnx"
    assert export_yolo(checkpoint, "--out", out)[-1] == f"{out}: output0 [1, 84, 8400]"
    assert make_detector("onnx", str(out), classes=[0]).layout == "yolov8"


def test_the_launcher_without_the_tools_venv_says_to_run_make_setup(tmp_path):
    (tmp_path / "scripts").mkdir()
    launcher = shutil.copy(TOOL, tmp_path / "scripts" / "export_yolo")
    run = subprocess.run([launcher, "yolov8n.yaml", "--out", tmp_path / "x.onnx"], capture_output=True, text=True)
    assert run.returncode == 1
    assert f"the tools venv {tmp_path / '.venv-yolo'}" in run.stderr and f"run 'make setup' in {tmp_path}" in run.stderr
