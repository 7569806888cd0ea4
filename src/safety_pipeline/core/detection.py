"""Person detection backends behind one interface: BGR images in, per-image boxes out.

``make_detector(backend, weights, ...)`` returns an object whose ``detect(images)`` takes a list of
BGR uint8 images (both images of a stereo pair, run as one batch where the backend allows) and
returns one :class:`Boxes` per image. Backends:

- ``builtin``: :class:`~safety_pipeline.core.detect_net.CentreNet` trained by ``train_detector``,
  run by onnxruntime or torch (``runtime``, RUNTIMES): every cell of the centre heatmap proposes
  its box, scored by its heat (at half weight unless it is a 3x3 peak), then NMS and box voting
  (:meth:`BuiltinDetector.decode`);
- ``onnx``: a YOLOv8 or YOLOv5 detection model exported to ONNX (the output layouts of
  YOLO_LAYOUTS, told apart by :func:`yolo_layout`; boxes as centre x, centre y, width, height in
  input pixels), run by onnxruntime with letterbox, class filter and NMS; no ultralytics needed;
- ``ultralytics``: a YOLOv8 ``.pt`` through the ultralytics package, when it is installed.

:func:`choose_backend` picks the backend from the weights file (:func:`backend_of_weights`) and
checks it against a backend the user named. Bad weights, a missing package or an unusable device
raise :class:`DetectorError` naming the cause. Each detector's ``warning`` is a caveat to show once
at start-up ("" when there is none).
"""
import ast
import io
import warnings
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from scipy.spatial import cKDTree
from scipy.special import expit

BACKENDS = ("builtin", "onnx", "ultralytics")
BACKEND_FILES = {"builtin": "a builtin checkpoint (.pt holding tensors only, written by train_detector)",
                 "onnx": "an ONNX export (.onnx)",
                 "ultralytics": "an ultralytics checkpoint (.pt pickling ultralytics classes)"}
YOLO_LAYOUTS = {"yolov8": "[batch, 4 + classes, anchors] (YOLOv8: cx, cy, w, h, class scores)",
                "yolov5": "[batch, anchors, 5 + classes] (YOLOv5: cx, cy, w, h, objectness, class scores)"}
LETTERBOX_FILL = 114  # grey of the YOLOv8 letterbox padding
# Builtin decoding (chosen on validation renders of the training distribution, models/MODEL_CARD.md)
NON_PEAK_WEIGHT = 0.5  # score of a cell that is not a 3x3 heat peak, relative to its heat
VOTE_IOU = 0.6         # a kept box becomes the heat-weighted mean of the cell boxes overlapping it this much
VOTE_FLOOR = 0.05      # heat from which a cell's box votes (or the confidence, if lower)
# Builtin runtimes: auto is onnxruntime on the cpu in float32 (the faster, models/MODEL_CARD.md), torch otherwise
RUNTIMES = ("auto", "torch", "onnxruntime")
RUNTIME_TOLERANCE = 1e-4  # largest difference from torch's outputs, on RUNTIME_CHECK_SHAPE, for onnxruntime
RUNTIME_CHECK_SHAPE = (2, 3, 64, 96)  # the seeded noise batch both runtimes run at start-up
BUILTIN_WARNING = ("the builtin detector is trained on the simulator's synthetic renders only and is not meant "
                   "for real cameras: there use a YOLOv8 model trained on real aerial images through backend onnx "
                   "(docs/nodes/point_cloud_generator.md: Your own YOLOv8 weights)")


class DetectorError(RuntimeError):
    """A detector that cannot be built (weights, package, device); the message names the cause."""


@dataclass
class Boxes:
    """Detections of one image: ``xyxy`` (n, 4) pixels, ``scores`` (n,), ``classes`` (n,) int."""
    xyxy: np.ndarray
    scores: np.ndarray
    classes: np.ndarray

    @staticmethod
    def empty():
        return Boxes(np.zeros((0, 4), np.float32), np.zeros(0, np.float32), np.zeros(0, np.int64))

    def __len__(self):
        return len(self.scores)

    def select(self, keep):
        return Boxes(self.xyxy[keep], self.scores[keep], self.classes[keep])


def box_area(boxes):
    """Areas of corner boxes (..., 4); an inverted side counts as 0, a NaN box gives NaN."""
    return np.prod(np.maximum(boxes[..., 2:] - boxes[..., :2], 0), axis=-1)


def box_iou(a, b):
    """IoU of corner boxes ``a`` and ``b`` (..., 4), broadcast against each other."""
    lt = np.maximum(a[..., :2], b[..., :2])
    rb = np.minimum(a[..., 2:], b[..., 2:])
    inter = np.prod(np.clip(rb - lt, 0, None), axis=-1)
    return inter / np.maximum(box_area(a) + box_area(b) - inter, 1e-9)


def iou_matrix(a, b):
    """IoU of every corner box in ``a`` (n, 4) with every one in ``b`` (m, 4): (n, m)."""
    a, b = np.asarray(a, float).reshape(-1, 4), np.asarray(b, float).reshape(-1, 4)
    return box_iou(a[:, None], b[None])


def vote(kept, boxes, weight, min_iou):
    """Each of the ``kept`` boxes (k, 4) as the ``weight``-weighted mean of the ``boxes`` (m, 4)
    that overlap it by ``min_iou`` (> 0.5) or more. Two boxes overlapping by more than half have
    each one's centre inside the other (else at most half of it would lie inside), so only the boxes
    whose centres lie within a kept box's extent are compared (a k-d tree in the max norm): the
    work follows the overlaps, not k x m."""
    if not min_iou > 0.5:
        raise ValueError(f"vote needs min_iou > 0.5, got {min_iou}")
    kept, boxes = np.asarray(kept, float).reshape(-1, 4), np.asarray(boxes, float).reshape(-1, 4)
    centres = (boxes[:, :2] + boxes[:, 2:]) / 2
    reach = np.maximum(kept[:, 2:] - kept[:, :2], 0).max(axis=1) / 2
    near = cKDTree(centres).query_ball_point((kept[:, :2] + kept[:, 2:]) / 2, reach, p=np.inf)
    rows = np.repeat(np.arange(len(kept)), [len(n) for n in near])
    cols = np.concatenate([np.asarray(n, np.int64) for n in near] + [np.zeros(0, np.int64)])
    w = np.where(box_iou(kept[rows], boxes[cols]) >= min_iou, weight[cols], 0.0)
    sums = np.zeros_like(kept)
    np.add.at(sums, rows, w[:, None] * boxes[cols])
    return sums / np.bincount(rows, weights=w, minlength=len(kept))[:, None]


def nms(boxes, confidence, iou_thresh, max_detections):
    """Per-class non-maximum suppression (OpenCV), best first, at most ``max_detections``."""
    if len(boxes) == 0:
        return boxes
    xywh = np.column_stack([boxes.xyxy[:, :2], boxes.xyxy[:, 2:] - boxes.xyxy[:, :2]]).astype(np.float64)
    keep = cv2.dnn.NMSBoxesBatched(xywh.tolist(), boxes.scores.astype(float).tolist(),
                                   boxes.classes.astype(int).tolist(), confidence, iou_thresh)
    keep = np.asarray(keep, dtype=np.int64).reshape(-1)
    keep = keep[np.argsort(-boxes.scores[keep], kind="stable")][:max_detections]
    return boxes.select(keep)


def _check_weights(weights):
    path = Path(weights)
    if not path.is_file():
        raise DetectorError(f"weights file {path} does not exist")
    try:
        with path.open("rb") as stream:
            stream.read(1)
    except OSError as error:
        raise DetectorError(f"weights file {path} cannot be read: {error.strerror}") from None
    return path


class BuiltinDetector:
    """The project's CentreNet person detector, its net run by ``runtime`` (one of RUNTIMES; the one
    in use is ``self.runtime``): ``onnxruntime`` runs the net exported in memory, on the cpu in
    float32, with torch's thread count (``torch.get_num_threads()`` at construction); ``torch``
    runs it in torch; ``auto`` is onnxruntime on the cpu in float32, torch otherwise. onnxruntime
    is only used when its outputs lie within ``tolerance`` of torch's on a seeded noise batch
    (RUNTIME_CHECK_SHAPE); when they do not, or the export fails, or device or half rule it out for
    an explicit ``onnxruntime``, the detector runs torch and its ``warning`` says why."""

    def __init__(self, weights, confidence=0.3, iou_thresh=0.5, max_detections=300, img_size=640,
                 device="cpu", half=False, runtime="auto", tolerance=RUNTIME_TOLERANCE):
        import torch
        from safety_pipeline.core.detect_net import STRIDE, CentreNet
        path = _check_weights(weights)
        try:
            checkpoint = torch.load(path, map_location="cpu", weights_only=True)
            model = CentreNet(checkpoint["width"])
            model.load_state_dict(checkpoint["state_dict"])
        except Exception as error:  # any unpickling / shape fault means unusable weights
            raise DetectorError(f"weights file {path} is not a builtin detector checkpoint: {error}") from None
        if device == "cuda" and not torch.cuda.is_available():
            raise DetectorError("device cuda requested but torch sees no CUDA device")
        if half and device != "cuda":
            raise DetectorError("half precision needs device cuda")
        self.torch, self.stride = torch, 2 * STRIDE  # the net needs sides divisible by 8
        self.device = torch.device(device)
        self.dtype = torch.float16 if half else torch.float32
        self.model = model.for_inference().to(self.device, self.dtype)
        self.names = list(checkpoint.get("classes", ["person"]))
        self.confidence, self.iou_thresh = confidence, iou_thresh
        self.max_detections, self.img_size = max_detections, img_size
        if runtime not in RUNTIMES:
            raise DetectorError(f"unknown runtime {runtime!r} (one of {', '.join(RUNTIMES)})")
        self.session, self.warning = None, BUILTIN_WARNING
        try:
            if runtime == "onnxruntime" and (device != "cpu" or half):
                raise DetectorError(f"it runs on the cpu in float32 only (device {device}, half {half})")
            if runtime != "torch" and device == "cpu" and not half:
                self.session = _onnx_session(self.model, tolerance)
        except DetectorError as error:
            self.warning = f"{BUILTIN_WARNING}. Runtime {runtime}: {error}; running torch instead"
        self.runtime = "torch" if self.session is None else "onnxruntime"

    def detect(self, images):
        h, w = images[0].shape[:2]
        if any(image.shape[:2] != (h, w) for image in images):
            raise ValueError("all images of one batch must have the same size")
        scale = self.img_size / max(h, w)
        size = (max(int(round(w * scale)), 1), max(int(round(h * scale)), 1))
        frames = [_as_bgr(image) for image in images]
        if size != (w, h):
            frames = [cv2.resize(f, size, interpolation=cv2.INTER_AREA if scale < 1 else cv2.INTER_LINEAR)
                      for f in frames]
        pad_h, pad_w = -size[1] % self.stride, -size[0] % self.stride
        batch = np.stack([np.pad(f, ((0, pad_h), (0, pad_w), (0, 0)), mode="edge") for f in frames])
        if self.session is None:
            with self.torch.inference_mode():
                # NHWC memory permuted to NCHW: a channels-last tensor, as the inference net expects
                x = self.torch.from_numpy(batch).to(self.device).permute(0, 3, 1, 2).to(self.dtype) / 255.0
                out = self.model(x).float().cpu().numpy()
        else:
            x = np.ascontiguousarray(batch.transpose(0, 3, 1, 2), dtype=np.float32)
            x /= np.float32(255.0)
            out = self.session.run(None, {"image": x})[0]
        heat = expit(out[:, 0])
        peak = [cv2.dilate(one, None) == one for one in heat]  # the 3x3 maxima (dilate: a 3x3 max filter)
        return [self.decode(*maps, scale, (w, h)) for maps in zip(out, heat, peak)]

    def decode(self, out, heat, peak, scale, size):
        """One image's boxes from CentreNet's output ``out`` (OUTPUTS, h, w), its ``heat`` (the
        sigmoid of the centre logit) and ``peak`` (the cells that are 3x3 heat maxima).

        Every cell proposes the box it regresses (trained so: TTFNet-style, each cell of a person's
        Gaussian core learns that person's box). A peak scores its heat, any other cell half its
        heat, so that the peaks come first and the other cells add the boxes that the 3x3 peaks hide
        (people standing close) at lower scores. After NMS each kept box is replaced by the
        heat-weighted mean of the cell boxes (heat from VOTE_FLOOR) overlapping it by VOTE_IOU or
        more: its neighbours' estimates of the same person tighten it.
        """
        from safety_pipeline.core.detect_net import STRIDE
        iy, ix = np.nonzero(heat >= min(self.confidence, VOTE_FLOOR))
        cx, cy = (ix + out[1, iy, ix]) * STRIDE, (iy + out[2, iy, ix]) * STRIDE
        bw, bh = np.exp(out[3, iy, ix]) * STRIDE, np.exp(out[4, iy, ix]) * STRIDE
        xyxy = np.column_stack([cx - bw / 2, cy - bh / 2, cx + bw / 2, cy + bh / 2]) / scale
        xyxy = np.clip(xyxy, 0, [size[0], size[1], size[0], size[1]]).astype(np.float32)
        weight = heat[iy, ix]
        scores = (weight * np.where(peak[iy, ix], 1.0, NON_PEAK_WEIGHT)).astype(np.float32)
        proposed = scores >= self.confidence
        boxes = nms(Boxes(xyxy[proposed], scores[proposed], np.zeros(int(proposed.sum()), np.int64)),
                    self.confidence, self.iou_thresh, self.max_detections)
        if len(boxes):  # each kept box votes for itself (its heat is at least its score)
            boxes.xyxy = vote(boxes.xyxy, xyxy, weight, VOTE_IOU).astype(np.float32)
        return boxes


def _session_options():
    """onnxruntime options with torch's thread count (the node's ``~threads``), idle threads sleeping."""
    import onnxruntime
    import torch
    options = onnxruntime.SessionOptions()
    options.intra_op_num_threads = torch.get_num_threads()
    # idle threads sleep instead of spinning: the cores go to the stereo matching and the other nodes
    options.add_session_config_entry("session.intra_op.allow_spinning", "0")
    return options


def _onnx_session(model, tolerance):
    """An onnxruntime session of the builtin inference net ``model`` (input ``image``, dynamic batch
    and sides), with torch's thread count, whose outputs on a seeded noise batch lie within
    ``tolerance`` of torch's; DetectorError naming the export's fault or the difference otherwise."""
    import onnxruntime
    import torch
    x = torch.rand(RUNTIME_CHECK_SHAPE, generator=torch.Generator().manual_seed(0))
    graph = io.BytesIO()
    try:
        with warnings.catch_warnings():  # the TorchScript exporter on purpose: torch.export's needs onnxscript
            warnings.simplefilter("ignore", DeprecationWarning)
            torch.onnx.export(model, x, graph, dynamo=False, opset_version=17, input_names=["image"],
                              dynamic_axes={"image": {0: "batch", 2: "height", 3: "width"}})
        session = onnxruntime.InferenceSession(graph.getvalue(), _session_options(), providers=["CPUExecutionProvider"])
        got = session.run(None, {"image": x.numpy()})[0]
    except Exception as error:  # any export or session fault leaves torch
        raise DetectorError(f"the net does not run in onnxruntime: {type(error).__name__}: {error}") from None
    with torch.inference_mode():
        difference = float(np.max(np.abs(got - model(x).numpy())))
    if not difference <= tolerance:
        raise DetectorError(f"onnxruntime's outputs differ from torch's by up to {difference:.2g} "
                            f"(tolerance {tolerance:g})")
    return session


def letterbox(image, size):
    """``(padded (size, size, 3), scale, (pad_x, pad_y))``: resized keeping the aspect, centred."""
    h, w = image.shape[:2]
    scale = min(size / h, size / w)
    new_w, new_h = int(round(w * scale)), int(round(h * scale))
    resized = cv2.resize(image, (new_w, new_h), interpolation=cv2.INTER_LINEAR) if (new_w, new_h) != (w, h) else image
    pad_x, pad_y = (size - new_w) / 2.0, (size - new_h) / 2.0
    top, left = int(round(pad_y - 0.1)), int(round(pad_x - 0.1))
    out = cv2.copyMakeBorder(resized, top, size - new_h - top, left, size - new_w - left, cv2.BORDER_CONSTANT,
                             value=(LETTERBOX_FILL,) * 3)
    return out, scale, (left, top)


def yolo_layout(shape, class_count=None):
    """The layout, a key of YOLO_LAYOUTS, of a YOLO ONNX output of ``shape`` ``[batch, rows,
    columns]`` (a dynamic axis as a name or None) from a model of ``class_count`` classes (None:
    unknown); DetectorError naming the shape and the layouts accepted when it fits neither.

    The channels (box, objectness in YOLOv5, class scores) lie along the rows in YOLOv8 and along
    the columns in YOLOv5, the anchors along the other axis, so the transposition decides:

    - a dynamic axis holds the anchors (exports with dynamic axes keep the channels fixed):
      ``[batch, 84, anchors]`` is YOLOv8, ``[batch, anchors, 85]`` YOLOv5;
    - with ``class_count`` known, the channels must be 4 + classes (YOLOv8) or 5 + classes (YOLOv5);
    - with it unknown, or when both axes still fit, the anchors are the longer fixed axis: at 640,
      ``[1, 84, 8400]`` is YOLOv8 with 80 classes and ``[1, 25200, 85]`` YOLOv5 with 80 classes
      (a model of few anchors, such as ``[1, 7, 6]``, needs its class count).

    So a YOLOv8 output transposed to ``[1, 8400, 84]`` fits no layout for 80 classes, and would
    read as YOLOv5 with 79 classes if the class count were unknown.
    """
    dims = list(shape)
    fits = []  # (layout, channels, anchors or None)
    if len(dims) == 3:
        rows, columns = (d if isinstance(d, int) else None for d in dims[1:])
        if rows and rows > 4 and class_count in (None, rows - 4):
            fits.append(("yolov8", rows, columns))
        if columns and columns > 5 and class_count in (None, columns - 5):
            fits.append(("yolov5", columns, rows))
    if class_count is None or len(fits) == 2:
        fits = [fit for fit in fits if fit[2] is None or fit[2] > fit[1]]
    if len(fits) == 1:
        return fits[0][0]
    classes = "" if class_count is None else f" for {class_count} classes"
    raise DetectorError(f"output shape {dims} fits no YOLO layout{classes}; layouts accepted: "
                        + " or ".join(YOLO_LAYOUTS.values()))


def decode_yolov8(output, confidence, classes=None):
    """One image's YOLOv8 output ``(4 + C, anchors)`` -> :class:`Boxes` in input pixels."""
    output = np.asarray(output, dtype=np.float32)
    return _decode(output[:4], output[4:], confidence, classes)


def decode_yolov5(output, confidence, classes=None):
    """One image's YOLOv5 output ``(anchors, 5 + C)`` -> :class:`Boxes` in input pixels, each
    class score times the anchor's objectness."""
    output = np.asarray(output, dtype=np.float32).T
    return _decode(output[:4], output[5:] * output[4], confidence, classes)


DECODERS = {"yolov8": decode_yolov8, "yolov5": decode_yolov5}


def _decode(cxcywh, scores, confidence, classes):
    """Each anchor's best class of ``scores`` (C, anchors), kept from ``confidence`` when it is one
    of ``classes`` (None: all), with its box ``cxcywh`` (4, anchors) as corners. As in ultralytics'
    NMS, the class filter comes after the best class: an anchor that is more car than person is
    not a person."""
    best = scores.argmax(axis=0)
    score = scores[best, np.arange(scores.shape[1])]
    keep = score >= confidence
    if classes is not None:
        keep &= np.isin(best, list(classes))
    cx, cy, w, h = cxcywh[:, keep]
    xyxy = np.column_stack([cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2]).astype(np.float32)
    return Boxes(xyxy, score[keep].astype(np.float32), best[keep].astype(np.int64))


class OnnxDetector:
    """A YOLOv8 or YOLOv5 ONNX export through onnxruntime (letterbox, class filter, NMS); its
    output layout is read from the model's output shape at start-up (:func:`yolo_layout`)."""
    warning = ""

    def __init__(self, weights, confidence=0.25, iou_thresh=0.45, max_detections=300, img_size=640,
                 device="cpu", half=False, classes=None):
        import onnxruntime
        path = _check_weights(weights)
        providers = ["CPUExecutionProvider"]
        if device == "cuda":
            if "CUDAExecutionProvider" not in onnxruntime.get_available_providers():
                raise DetectorError("device cuda requested but onnxruntime has no CUDAExecutionProvider "
                                    "(install onnxruntime-gpu)")
            providers.insert(0, "CUDAExecutionProvider")
        try:
            self.session = onnxruntime.InferenceSession(str(path), _session_options(), providers=providers)
        except Exception as error:
            raise DetectorError(f"weights file {path} is not a usable ONNX model: {error}") from None
        entry = self.session.get_inputs()[0]
        if len(entry.shape) != 4:
            raise DetectorError(f"weights file {path}: input {entry.name} has shape {entry.shape}, expected [N, 3, H, W]")
        self.input_name = entry.name
        self.dtype = np.float16 if entry.type == "tensor(float16)" else np.float32
        if half and self.dtype != np.float16:
            raise DetectorError(f"half requested but {path} takes float32 input (export it with half=True)")
        fixed = [s for s in entry.shape[2:] if isinstance(s, int)]
        self.img_size = fixed[0] if fixed else img_size  # a static export dictates its size
        self.batch = entry.shape[0] if isinstance(entry.shape[0], int) else None
        metadata = self.session.get_modelmeta().custom_metadata_map
        self.names = _names(metadata.get("names"))
        output = self.session.get_outputs()[0]
        try:
            self.layout = yolo_layout(output.shape, len(self.names) or None)
        except DetectorError as error:
            raise DetectorError(f"weights file {path}: output {output.name}: {error}") from None
        rows, columns = output.shape[1:]
        _check_classes(path, classes, rows - 4 if self.layout == "yolov8" else columns - 5, self.names)
        self.confidence, self.iou_thresh, self.max_detections = confidence, iou_thresh, max_detections
        self.classes = classes

    def detect(self, images):
        prepared = [letterbox(_as_bgr(image)[..., ::-1], self.img_size) for image in images]  # YOLO takes RGB
        batch = np.stack([p[0] for p in prepared]).transpose(0, 3, 1, 2).astype(self.dtype) / self.dtype(255.0)
        if self.batch is None:
            outputs = self.session.run(None, {self.input_name: batch})[0]
        else:
            outputs = np.concatenate([self.session.run(None, {self.input_name: batch[i:i + self.batch]})[0]
                                      for i in range(0, len(batch), self.batch)])
        results = []
        for output, image, (_, scale, (pad_x, pad_y)) in zip(outputs, images, prepared):
            # NMS on the whole boxes, then clipped to the image (as ultralytics): clipping first would
            # change the overlaps of boxes that cross the image border
            boxes = nms(DECODERS[self.layout](output, self.confidence, self.classes), self.confidence,
                        self.iou_thresh, self.max_detections)
            h, w = image.shape[:2]
            boxes.xyxy = np.clip((boxes.xyxy - [pad_x, pad_y, pad_x, pad_y]) / scale, 0, [w, h, w, h]).astype(np.float32)
            results.append(boxes)
        return results


def _check_classes(path, classes, count, names):
    """DetectorError naming the ids of ``classes`` (None: all) that the model of weights ``path``,
    with ``count`` classes of ``names`` (empty when the file has none), does not have."""
    missing = sorted(set(classes or ()) - set(range(count)))
    if missing:
        known = (", ".join(f"{i} {name}" for i, name in enumerate(names)) if names
                 else f"ids 0 to {count - 1} (no names in the file)")
        raise DetectorError(f"weights file {path}: classes {list(classes)} asked for, but the model has no class "
                            f"{', '.join(map(str, missing))}; its classes: {known}")


def _names(text):
    """Class names from an ultralytics export's ``names`` metadata (a dict literal)."""
    try:
        names = ast.literal_eval(text) if text else {}
    except (ValueError, SyntaxError):
        return []
    if isinstance(names, dict):
        return [str(names[k]) for k in sorted(names)]
    return [str(n) for n in names] if isinstance(names, (list, tuple)) else []


class UltralyticsDetector:
    """A YOLOv8 ``.pt`` through the ultralytics package (the paper's way)."""
    warning = ""

    def __init__(self, weights, confidence=0.25, iou_thresh=0.45, max_detections=300, img_size=640,
                 device="cpu", half=False, classes=None):
        path = _check_weights(weights)
        try:
            from ultralytics import YOLO
        except ImportError:
            raise DetectorError(f"backend ultralytics needs the ultralytics package, which is not installed: export "
                                f"the model to ONNX for backend onnx, scripts/export_yolo {path} --out "
                                f"{path.with_suffix('.onnx')} (or pip install ultralytics, with a torchvision "
                                f"that imports beside this torch)") from None
        try:
            self.model = YOLO(str(path))
        except Exception as error:
            raise DetectorError(f"weights file {path} cannot be loaded by ultralytics: {error}") from None
        self.names = [str(self.model.names[k]) for k in sorted(self.model.names)]
        _check_classes(path, classes, len(self.names), self.names)
        self.options = dict(conf=confidence, iou=iou_thresh, max_det=max_detections, imgsz=img_size,
                            device=device, half=half, classes=classes, verbose=False)

    def detect(self, images):
        results = self.model.predict([_as_bgr(image) for image in images], **self.options)
        return [Boxes(r.boxes.xyxy.cpu().numpy().astype(np.float32), r.boxes.conf.cpu().numpy().astype(np.float32),
                      r.boxes.cls.cpu().numpy().astype(np.int64)) for r in results]


def _as_bgr(image):
    return np.repeat(image[..., None], 3, axis=2) if image.ndim == 2 else image


def backend_of_weights(weights):
    """The backend that runs the weights file ``weights``, from the file itself: ``.onnx`` -> onnx
    (its output layout is checked when the detector is built); ``.pt`` -> ultralytics when its
    pickle names ultralytics classes, builtin when it holds tensors only. Any other file raises
    DetectorError naming what was found."""
    path = _check_weights(weights)
    suffix = path.suffix.lower()
    if suffix == ".onnx":
        return "onnx"
    if suffix != ".pt":
        raise DetectorError(f"weights file {path}: suffix {path.suffix or '(none)'} fits no backend; expected "
                            + "; ".join(f"{b}: {what}" for b, what in BACKEND_FILES.items()))
    import torch
    try:
        pickled = torch.serialization.get_unsafe_globals_in_checkpoint(path)  # read, not unpickled
    except Exception as error:
        raise DetectorError(f"weights file {path} is not a torch checkpoint: {error}") from None
    if not pickled:
        return "builtin"
    if any(name.startswith("ultralytics.") for name in pickled):
        return "ultralytics"
    raise DetectorError(f"weights file {path} pickles {', '.join(sorted(pickled))}: neither {BACKEND_FILES['builtin']} "
                        f"nor {BACKEND_FILES['ultralytics']} (a YOLOv5 .pt runs once exported to ONNX: "
                        f"yolov5's export.py --include onnx)")


def choose_backend(backend, weights, builtin_weights):
    """``(backend, weights file)`` from the user's ``backend`` and ``weights``: an empty ``backend``
    is the weights file's (:func:`backend_of_weights`), empty ``weights`` are ``builtin_weights``
    (for backend builtin only); a backend named beside weights must be the file's."""
    if not weights:
        if backend not in ("", "builtin"):
            raise DetectorError(f"backend {backend} needs weights: {BACKEND_FILES.get(backend, 'a weights file')}")
        return "builtin", builtin_weights
    found = backend_of_weights(weights)
    if backend and backend != found:
        raise DetectorError(f"backend {backend} does not fit weights {weights}, which is {BACKEND_FILES[found]}, "
                            f"for backend {found}; leave backend empty to take it from the file")
    return found, weights


def make_detector(backend, weights, confidence=0.3, iou_thresh=0.5, max_detections=300, img_size=640,
                  device="cpu", half=False, classes=None, runtime="auto"):
    """The detector of ``backend`` (one of BACKENDS); ``classes`` filters the YOLO backends' classes,
    ``runtime`` (one of RUNTIMES) runs the builtin net."""
    if backend == "builtin":
        return BuiltinDetector(weights, confidence, iou_thresh, max_detections, img_size, device, half, runtime)
    kinds = {"onnx": OnnxDetector, "ultralytics": UltralyticsDetector}
    if backend not in kinds:
        raise DetectorError(f"unknown backend {backend!r} (one of {', '.join(BACKENDS)})")
    return kinds[backend](weights, confidence, iou_thresh, max_detections, img_size, device, half, classes)
