"""Detection backends: YOLOv8 ONNX decoding on a model built here, the builtin detector on fresh
renders (onnxruntime, its default runtime, finds torch's boxes; a mismatch falls back to torch),
and the start-up errors (missing weights, missing ultralytics)."""
import importlib.util

import numpy as np
import pytest
from onnx import TensorProto

from safety_pipeline.core.detection import (BUILTIN_WARNING, BuiltinDetector, DetectorError, OnnxDetector,
                                            decode_yolov8, iou_matrix, letterbox, make_detector, vote)
from safety_pipeline.tools.detector_data import SceneMaker

from conftest import REPO
from onnx_models import yolo_model

WEIGHTS = REPO / "models" / "person_detector.pt"
SIZE = 64  # the tiny model's square input


def column(cx, cy, w, h, scores):
    return [cx, cy, w, h] + list(scores)


# Input pixels of a 128 x 96 image letterboxed into 64 x 64: scale 0.5, 8 rows of padding on top.
PREDICTIONS = np.array([
    column(32, 18, 8, 6, [0.9, 0.1, 0.0]),    # person -> (56, 14, 72, 26) in the image
    column(33, 18, 8, 6, [0.6, 0.0, 0.0]),    # the same person again, weaker: NMS removes it
    column(10, 40, 4, 8, [0.05, 0.8, 0.0]),   # a car: filtered by classes=[0]
    column(50, 30, 6, 6, [0.1, 0.0, 0.0]),    # a weak person: below the confidence
    column(12, 20, 6, 10, [0.0, 0.0, 0.7]),   # a bike
    column(48, 50, 10, 4, [0.4, 0.3, 0.0]),   # person -> (86, 80, 106, 88)
]).T


def test_letterbox_keeps_the_aspect_and_centres():
    image = np.full((96, 128, 3), 7, np.uint8)
    out, scale, (pad_x, pad_y) = letterbox(image, SIZE)
    assert out.shape == (SIZE, SIZE, 3) and scale == 0.5 and (pad_x, pad_y) == (0, 8)
    assert np.all(out[:8] == 114) and np.all(out[56:] == 114) and np.all(out[8:56] == 7)


def test_decode_yolov8_layout_and_class_filter():
    boxes = decode_yolov8(PREDICTIONS, 0.25)
    assert len(boxes) == 5 and boxes.classes.tolist() == [0, 0, 1, 2, 0]
    np.testing.assert_allclose(boxes.xyxy[0], [28, 15, 36, 21])
    people = decode_yolov8(PREDICTIONS, 0.25, classes=[0])
    assert people.classes.tolist() == [0, 0, 0]  # the car's best class is car: dropped, not read as a person
    np.testing.assert_allclose(people.scores, [0.9, 0.6, 0.4])


def test_onnx_backend_letterbox_nms_and_batch(tmp_path):
    path = yolo_model(tmp_path / "tiny.onnx", PREDICTIONS)
    detector = make_detector("onnx", str(path), confidence=0.25, iou_thresh=0.45, classes=[0])
    assert detector.names == ["person", "car", "bike"] and detector.img_size == SIZE
    images = [np.zeros((96, 128, 3), np.uint8), np.zeros((96, 128), np.uint8)]  # colour and mono
    results = detector.detect(images)  # a batch-1 export runs image by image
    assert len(results) == 2
    for boxes in results:
        assert boxes.classes.tolist() == [0, 0]
        np.testing.assert_allclose(boxes.xyxy, [[56, 14, 72, 26], [86, 80, 106, 88]], atol=1e-4)
        np.testing.assert_allclose(boxes.scores, [0.9, 0.4], atol=1e-6)
    every = make_detector("onnx", str(path), confidence=0.25, iou_thresh=0.45, classes=None).detect(images[:1])[0]
    assert sorted(every.classes.tolist()) == [0, 0, 1, 2]
    capped = make_detector("onnx", str(path), confidence=0.25, max_detections=1, classes=None).detect(images[:1])[0]
    assert capped.scores.tolist() == pytest.approx([0.9])
    assert detector.warning == ""  # no start-up caveat: the user's own model


def test_onnx_half_needs_a_float16_export(tmp_path):
    path = yolo_model(tmp_path / "tiny.onnx", PREDICTIONS)
    with pytest.raises(DetectorError, match="half requested"):
        OnnxDetector(str(path), half=True)
    half = yolo_model(tmp_path / "half.onnx", PREDICTIONS, dtype=TensorProto.FLOAT16)
    boxes = OnnxDetector(str(half), half=True, classes=[0]).detect([np.zeros((96, 128, 3), np.uint8)])[0]
    assert len(boxes) == 2


def test_missing_or_unreadable_weights_name_the_path(tmp_path):
    missing = tmp_path / "nowhere" / "model.onnx"
    for backend in ("builtin", "onnx"):
        with pytest.raises(DetectorError, match=str(missing)):
            make_detector(backend, str(missing))
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(b"not a model")
    for backend in ("builtin", "onnx"):
        with pytest.raises(DetectorError, match=str(garbage)):
            make_detector(backend, str(garbage))
    with pytest.raises(DetectorError, match="unknown backend"):
        make_detector("yolo9000", str(garbage))


@pytest.mark.skipif(importlib.util.find_spec("ultralytics") is not None, reason="ultralytics is installed here")
def test_ultralytics_backend_without_the_package_says_what_to_install(tmp_path):
    with pytest.raises(DetectorError, match="pip install ultralytics"):
        make_detector("ultralytics", str(WEIGHTS))


def test_builtin_detector_finds_people_on_fresh_renders():
    """Scene and ground seeds used neither by training nor by eval_detector."""
    detector = make_detector("builtin", str(WEIGHTS), confidence=0.3)
    assert detector.warning == BUILTIN_WARNING  # the node shows it once at start-up
    assert "synthetic renders" in BUILTIN_WARNING and "backend onnx" in BUILTIN_WARNING
    maker = SceneMaker(range(3000, 3003))
    hits = people = false = 0
    for seed in range(6):
        scene = maker.make(7_000_000_000 + seed, altitude=(6.0, 22.0))
        boxes = detector.detect([scene.left, scene.right])[0]  # both images of the pair in one batch
        truth = scene.boxes[~scene.ignore]
        iou = iou_matrix(boxes.xyxy, truth)
        near_ignored = iou_matrix(boxes.xyxy, scene.boxes[scene.ignore]).max(axis=1, initial=0) >= 0.3
        people += len(truth)
        hits += int((iou.max(axis=0, initial=0) >= 0.5).sum())
        false += int(((iou.max(axis=1, initial=0) < 0.5) & ~near_ignored).sum())
    assert people >= 20
    # The shipped model's held-out figures (models/MODEL_CARD.md): recall 0.81, precision 0.73 at
    # IoU 0.5; below these bounds it is broken, not just a little worse.
    assert hits >= 0.7 * people, (hits, people)
    assert false <= 0.35 * people, (false, people)


def test_the_builtin_default_runtime_is_onnxruntime_and_finds_torchs_boxes():
    """On renders (scene and ground seeds as above), both images of each pair in one batch."""
    default = make_detector("builtin", str(WEIGHTS), confidence=0.3)
    torch_run = make_detector("builtin", str(WEIGHTS), confidence=0.3, runtime="torch")
    assert (default.runtime, torch_run.runtime) == ("onnxruntime", "torch")
    assert default.warning == BUILTIN_WARNING  # no fallback
    maker = SceneMaker(range(3000, 3003))
    boxes = 0
    for seed in range(4):
        scene = maker.make(7_000_000_000 + seed, altitude=(6.0, 22.0))
        pair = [scene.left, scene.right]
        for got, want in zip(default.detect(pair), torch_run.detect(pair)):
            assert len(got) == len(want)
            np.testing.assert_allclose(got.xyxy, want.xyxy, atol=1e-3)  # px, of boxes up to 640 px
            np.testing.assert_allclose(got.scores, want.scores, atol=1e-5)
            boxes += len(got)
    assert boxes >= 20


def test_the_builtin_detector_runs_torch_with_a_warning_when_onnxruntime_differs():
    """A tolerance of 0: onnxruntime's float rounding differs from torch's (by about 1e-6)."""
    detector = BuiltinDetector(str(WEIGHTS), runtime="auto", tolerance=0.0)
    assert detector.runtime == "torch"
    assert detector.warning.startswith(BUILTIN_WARNING + ". Runtime auto: onnxruntime's outputs differ from torch's "
                                       "by up to ")
    assert detector.warning.endswith("(tolerance 0); running torch instead")
    with pytest.raises(DetectorError, match="unknown runtime 'tensorrt' \\(one of auto, torch, onnxruntime\\)"):
        make_detector("builtin", str(WEIGHTS), runtime="tensorrt")


def centrenet_maps(people, shape=(12, 16)):
    """CentreNet output (OUTPUTS, h, w), heat and 3x3 peaks with each ``(cell (i, j), heat, box in
    cells (cx, cy, w, h))`` written at its cell; heat 0.01 and a 1-cell box elsewhere."""
    from safety_pipeline.core.detect_net import OUTPUTS
    out = np.zeros((OUTPUTS,) + shape, np.float32)
    heat = np.full(shape, 0.01, np.float32)
    for (i, j), h, (cx, cy, w, bh) in people:
        heat[i, j] = h
        out[1:, i, j] = cx - j, cy - i, np.log(w), np.log(bh)
    padded = np.pad(heat, 1, constant_values=-1)
    around = np.max([padded[a:a + shape[0], b:b + shape[1]] for a in range(3) for b in range(3)], axis=0)
    return out, heat, heat == around


def test_builtin_decode_finds_a_neighbour_hidden_by_the_peak_and_votes_the_boxes():
    detector = make_detector("builtin", str(WEIGHTS), confidence=0.3)
    # Two people side by side, one cell apart: only the first is a 3x3 peak.
    out, heat, peak = centrenet_maps([((5, 5), 0.9, (5.0, 5.0, 1.5, 2.0)), ((5, 6), 0.8, (6.4, 5.0, 1.2, 2.0))])
    assert peak[5, 5] and not peak[5, 6]
    boxes = detector.decode(out, heat, peak, 1.0, (64, 48))
    assert len(boxes) == 2, boxes
    np.testing.assert_allclose(boxes.scores, [0.9, 0.4], rtol=1e-6)  # the hidden one at half its heat
    np.testing.assert_allclose(boxes.xyxy[1], np.array([6.4 - 0.6, 4.0, 6.4 + 0.6, 6.0]) * 4, atol=1e-4)
    # A neighbour cell repeating the peak's person is suppressed; but it votes for the kept box.
    out, heat, peak = centrenet_maps([((5, 5), 0.9, (5.0, 5.0, 2.0, 2.0)), ((5, 6), 0.6, (5.3, 5.0, 2.0, 2.0))])
    boxes = detector.decode(out, heat, peak, 1.0, (64, 48))
    assert len(boxes) == 1
    vote = (0.9 * 5.0 + 0.6 * 5.3) / 1.5  # the heat-weighted mean centre
    np.testing.assert_allclose(boxes.xyxy[0], np.array([vote - 1, 4.0, vote + 1, 6.0]) * 4, atol=1e-4)
    # A box overlapping the kept one by less than VOTE_IOU does not move it.
    out, heat, peak = centrenet_maps([((5, 5), 0.9, (5.0, 5.0, 2.0, 2.0)), ((5, 6), 0.6, (6.0, 5.0, 2.0, 2.0))])
    boxes = detector.decode(out, heat, peak, 1.0, (64, 48))
    np.testing.assert_allclose(boxes.xyxy[0], np.array([4.0, 4.0, 6.0, 6.0]) * 4, atol=1e-4)


def test_vote_over_the_overlapping_boxes_equals_the_dense_vote():
    """The k-d tree vote gives the weighted mean over every box overlapping by min_iou, as the
    dense k x m IoU matrix does, on a crowd of overlapping boxes of many sizes."""
    rng = np.random.default_rng(7)
    centres = rng.uniform(0, 200, (60, 2))
    boxes = []
    for c in centres:   # each person proposed by a dozen jittered cell boxes
        size = rng.uniform(4, 30, 2)
        for _ in range(12):
            jitter_c, jitter_s = c + rng.normal(0, 1.5, 2), size * rng.uniform(0.8, 1.25, 2)
            boxes.append(np.concatenate([jitter_c - jitter_s / 2, jitter_c + jitter_s / 2]))
    boxes = np.array(boxes)
    weight = rng.uniform(0.05, 1.0, len(boxes))
    kept = boxes[::12]
    for min_iou in (0.51, 0.6, 0.9):
        votes = (iou_matrix(kept, boxes) >= min_iou) * weight[None]
        dense = (votes @ boxes) / votes.sum(axis=1, keepdims=True)
        np.testing.assert_allclose(vote(kept, boxes, weight, min_iou), dense, rtol=1e-12, atol=1e-9)
    with pytest.raises(ValueError, match="min_iou > 0.5"):
        vote(kept, boxes, weight, 0.5)
