"""eval_detector: the person detector and the stereo pipeline on held-out seeded renders.

Held-out means scene seeds from EVAL_SEED_BASE, ground textures EVAL_GROUND_SEEDS; training uses
scene seeds below 10^9 and ground seeds 1000-1039 (``train_detector``). Prints

- precision and recall at the detector's confidence (IoU 0.5), mAP50 and mAP50-95 (COCO-style
  101-point interpolation) on the left images of scenes at 5-30 m; people cut by the image border
  have the box of their visible part (``detector_data``), "ignore" when it is less than half of
  their whole box (a detection on one is neither a hit nor a false alarm);
- CPU time per stereo pair at the camera's resolution (detect both images as one batch, match,
  triangulate), median and p95, with the node's thread count (``--threads``), side by side on the
  same pairs: the detector by the node's default path (for the builtin: onnxruntime, where its
  outputs match torch's), the builtin in torch, and YOLOv8n through the onnx backend (``--yolov8n``,
  else exported from ultralytics' yolov8n.yaml with random weights by ``scripts/export_yolo`` into
  a temporary folder, made afresh each run so that it always follows the exporter and its
  ultralytics); the detectors take turns on each pair, in every order in rotation, so that the
  host's load hits them alike;
- the horizontal error of the triangulated people against ground truth at 10 m altitude (points
  assigned to people one-to-one within ``GATE`` m, people cut by the image border included so that
  their points are not counted as false; the error and the share found over the people in view),
  median and p95, and the share of the people in view that got a point.

With ``--json`` the last line is one JSON object with every figure.
"""
import argparse
import itertools
import json
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import rospkg
import torch
from scipy.optimize import linear_sum_assignment

from safety_pipeline.core.detection import DetectorError, choose_backend, iou_matrix, make_detector
from safety_pipeline.core.stereo import StereoGeometry, StereoMatcher
from safety_pipeline.tools.detector_data import SceneMaker

EVAL_SEED_BASE = 9_000_000_000
EVAL_GROUND_SEEDS = range(2000, 2010)
IOUS = np.linspace(0.5, 0.95, 10)
GATE = 1.5  # m: a point further from every person is a false point
PAPER = "paper Table II, YOLOv8 on Okutama: precision 0.80-0.82, mAP50 0.77-0.81 (different data: real aerial video)"


def match_image(pred, scores, gt, ignore, threshold):
    """Per detection (best first): 1 hit, 0 false alarm, -1 on an ignore box (not counted)."""
    order = np.argsort(-scores, kind="stable")
    outcome = np.zeros(len(pred), int)
    iou = iou_matrix(pred, gt)
    taken = np.zeros(len(gt), bool)
    for k in order:
        if len(gt) == 0:
            break
        candidates = np.where(~taken & ~ignore, iou[k], -1.0)
        j = int(np.argmax(candidates))
        if candidates[j] >= threshold:
            taken[j], outcome[k] = True, 1
        elif np.any(ignore) and np.max(np.where(ignore, iou[k], -1.0)) >= threshold:
            outcome[k] = -1
    return outcome


def average_precision(scores, outcomes, positives):
    """COCO 101-point interpolated AP of detections (scores, outcomes 1/0) with ``positives`` people."""
    keep = outcomes >= 0
    scores, hits = scores[keep], outcomes[keep]
    if positives == 0:
        return float("nan")
    order = np.argsort(-scores, kind="stable")
    tp = np.cumsum(hits[order])
    precision = tp / np.arange(1, len(tp) + 1)
    recall = tp / positives
    envelope = np.maximum.accumulate(precision[::-1])[::-1] if len(precision) else precision
    grid = np.linspace(0, 1, 101)
    index = np.searchsorted(recall, grid, side="left")
    return float(np.mean([envelope[i] if i < len(envelope) else 0.0 for i in index]))


def detection_metrics(detector, scenes, confidence):
    per_iou = {t: ([], []) for t in IOUS}
    positives = 0
    for scene in scenes:
        boxes = detector.detect([scene.left])[0]
        positives += int((~scene.ignore).sum())
        for t in IOUS:
            per_iou[t][0].append(boxes.scores)
            per_iou[t][1].append(match_image(boxes.xyxy, boxes.scores, scene.boxes, scene.ignore, t))
    aps, result = [], {}
    for t in IOUS:
        scores, outcomes = np.concatenate(per_iou[t][0]), np.concatenate(per_iou[t][1])
        aps.append(average_precision(scores, outcomes, positives))
        if t == IOUS[0]:
            above = (scores >= confidence) & (outcomes >= 0)
            hits = int(outcomes[above].sum())
            result.update(precision=hits / max(int(above.sum()), 1), recall=hits / max(positives, 1))
    result.update(map50=aps[0], map50_95=float(np.mean(aps)), people=positives, images=len(scenes))
    return result


def stereo_errors(detectors, matcher, scenes):
    """Per-pair times (ms) of each of ``detectors`` (name -> detector; on each pair they take turns
    in one of their orders, every order in rotation) and horizontal errors (m) of the first one's
    triangulated points."""
    times, errors, people, found, false_points = {name: [] for name in detectors}, [], 0, 0, 0
    first, orders = next(iter(detectors)), itertools.cycle(itertools.permutations(detectors))
    for scene in scenes:
        geometry = StereoGeometry.from_P(scene.camera.P(), scene.camera.P(right=True))
        for name in next(orders):
            start = time.perf_counter()
            left, right = detectors[name].detect([scene.left, scene.right])
            pairs, lone_l, lone_r, disparities = matcher.match(geometry, scene.left, scene.right, left, right)
            # the camera pose in the map (z = 0 is the ground) for the height check, as the node has it from tf
            points = matcher.points(geometry, left, right, pairs, lone_l, lone_r, disparities, scene.T_map_optical)
            times[name].append(1000 * (time.perf_counter() - start))
            if name == first:
                result = points
        world = result.points @ scene.T_map_optical[:3, :3].T + scene.T_map_optical[:3, 3]
        # Points are assigned to every person, those cut by the image border ("ignore") included: a
        # point on one is no false point, but only the people in view count for the error and recall.
        truth, in_view = scene.positions, ~scene.ignore
        people += int(in_view.sum())
        if len(truth) == 0 or len(world) == 0:
            false_points += len(world)
            continue
        distance = np.linalg.norm(world[:, None, :2] - truth[None], axis=2)
        rows, cols = linear_sum_assignment(np.where(distance <= GATE, distance, 1e6))
        ok = distance[rows, cols] <= GATE
        counted = ok & in_view[cols]
        errors.extend(distance[rows[counted], cols[counted]].tolist())
        found += int(counted.sum())
        false_points += len(world) - int(ok.sum())
    return {name: np.array(t) for name, t in times.items()}, np.array(errors), people, found, false_points


def export_yolov8n(folder):
    """YOLOv8n (ultralytics' yolov8n.yaml, random weights) exported to ONNX at 640 by scripts/export_yolo."""
    path = Path(folder) / "yolov8n.onnx"
    exporter = Path(rospkg.RosPack().get_path("safety_pipeline")) / "scripts" / "export_yolo"
    done = subprocess.run([str(exporter), "yolov8n.yaml", "--out", str(path), "--imgsz", "640", "--seed", "0"],
                          capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"eval_detector: {exporter} failed ({done.stderr.strip() or done.stdout.strip()}); "
                         f"give a YOLOv8n ONNX export with --yolov8n FILE.onnx")
    return str(path)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--weights", default="", help="default: the package's models/person_detector.pt")
    parser.add_argument("--backend", default="", help="default: the backend of --weights (the node's ~backend)")
    parser.add_argument("--confidence", type=float, default=0.3, help="the node's ~confidence")
    parser.add_argument("--scenes", type=int, default=150, help="held-out scenes for the detection metrics")
    parser.add_argument("--stereo-scenes", type=int, default=60, help="held-out scenes at 10 m for the stereo error")
    parser.add_argument("--threads", type=int, default=2, help="CPU threads (the node's ~threads)")
    parser.add_argument("--yolov8n", default="", help="a YOLOv8n ONNX export timed beside the detector; default: "
                        "yolov8n.yaml (random weights) exported at 640 by scripts/export_yolo into a temporary folder")
    parser.add_argument("--json", action="store_true", help="end with one JSON line of every figure")
    args = parser.parse_args(argv)
    args.backend, args.weights = choose_backend(
        args.backend, args.weights, f"{rospkg.RosPack().get_path('safety_pipeline')}/models/person_detector.pt")
    torch.set_num_threads(args.threads)
    with tempfile.TemporaryDirectory() as folder:
        try:
            yolov8n = make_detector("onnx", args.yolov8n or export_yolov8n(folder), confidence=args.confidence,
                                    classes=[0])
        except DetectorError as error:
            raise SystemExit(f"eval_detector: the YOLOv8n export: {error}") from None
        figures = evaluate(args, yolov8n,
                           args.yolov8n or "yolov8n.yaml, random weights: its speed does not depend on them")
    if args.json:
        print(json.dumps(figures))


def evaluate(args, yolov8n, yolov8n_source):
    """Every figure, printed as it comes; ``yolov8n`` is the YOLOv8n detector timed beside, made from
    ``yolov8n_source`` (a file, or what scripts/export_yolo made)."""
    # mAP needs the low-confidence detections too; precision/recall are read at --confidence.
    detector = make_detector(args.backend, args.weights, confidence=0.05)
    maker = SceneMaker(EVAL_GROUND_SEEDS)
    scenes = [maker.make(EVAL_SEED_BASE + i) for i in range(args.scenes)]
    metrics = detection_metrics(detector, scenes, args.confidence)
    print(f"detection on {metrics['images']} held-out renders at 5-30 m ({metrics['people']} people): "
          f"precision {metrics['precision']:.3f}  recall {metrics['recall']:.3f}  (confidence {args.confidence}, IoU 0.5)  "
          f"mAP50 {metrics['map50']:.3f}  mAP50-95 {metrics['map50_95']:.3f}")
    print(f"  beside {PAPER}")

    detector = make_detector(args.backend, args.weights, confidence=args.confidence)
    name = f"{args.backend} by {detector.runtime}" if args.backend == "builtin" else args.backend
    detectors = {name: detector, "YOLOv8n": yolov8n}
    if args.backend == "builtin" and detector.runtime != "torch":  # else the detector is the builtin by torch
        detectors["builtin by torch"] = make_detector("builtin", args.weights, confidence=args.confidence,
                                                      runtime="torch")
    matcher = StereoMatcher()
    stereo = [maker.make(EVAL_SEED_BASE + 500_000 + i, altitude=10.0) for i in range(args.stereo_scenes)]
    for each in detectors.values():
        each.detect([stereo[0].left, stereo[0].right])  # warm-up
    times, errors, people, found, false_points = stereo_errors(detectors, matcher, stereo)
    medians = {key: float(np.median(t)) for key, t in times.items()}
    width, height = stereo[0].camera.width, stereo[0].camera.height
    figures = dict(metrics, confidence=args.confidence,
                   stereo_pair_ms_median=medians[name], stereo_pair_ms_p95=float(np.percentile(times[name], 95)),
                   threads=args.threads, resolution=[width, height],
                   horizontal_error_m_median=float(np.median(errors)) if len(errors) else float("nan"),
                   horizontal_error_m_p95=float(np.percentile(errors, 95)) if len(errors) else float("nan"),
                   stereo_people=people, stereo_people_found=found, stereo_false_points=false_points,
                   detector=name, pair_ms_median=medians[name],
                   yolov8n_pair_ms_median=medians["YOLOv8n"],
                   speed_ratio_vs_yolov8n=medians[name] / medians["YOLOv8n"])
    print(f"stereo pair {width}x{height} (detect + match + triangulate, {args.threads} threads, {name}): "
          f"median {figures['stereo_pair_ms_median']:.1f} ms  p95 {figures['stereo_pair_ms_p95']:.1f} ms  (target <= 40 ms)")
    if "builtin by torch" in medians:
        figures.update(builtin_torch_pair_ms_median=medians["builtin by torch"],
                       speed_ratio_vs_builtin_torch=medians[name] / medians["builtin by torch"])
        print(f"  builtin by torch on the same pairs: median {medians['builtin by torch']:.1f} ms "
              f"({name} {figures['speed_ratio_vs_builtin_torch']:.2f}x of it)")
    threads = yolov8n.session.get_session_options().intra_op_num_threads
    threads = f"{threads} threads" if threads else "onnxruntime's default threads, one per core"
    print(f"  YOLOv8n ({yolov8n_source}; backend onnx, {yolov8n.img_size} px letterbox, {threads}) on the same "
          f"pairs: median {medians['YOLOv8n']:.1f} ms ({name} {figures['speed_ratio_vs_yolov8n']:.2f}x of it)")
    print(f"horizontal error at 10 m altitude over {found} of {people} people in view "
          f"({false_points} points farther than {GATE} m from everyone): median "
          f"{figures['horizontal_error_m_median']:.3f} m  p95 {figures['horizontal_error_m_p95']:.3f} m  (target median <= 0.3 m)")
    return figures
