"""eval_detector: the person detector and the stereo pipeline on held-out seeded renders.

Held-out means scene seeds from EVAL_SEED_BASE, ground textures EVAL_GROUND_SEEDS; training uses
scene seeds below 10^9 and ground seeds 1000-1039 (``train_detector``). Prints

- precision and recall at the detector's confidence (IoU 0.5), mAP50 and mAP50-95 (COCO-style
  101-point interpolation) on the left images of scenes at 5-30 m; people cut by the image border
  have the box of their visible part (``detector_data``), "ignore" when it is less than half of
  their whole box (a detection on one is neither a hit nor a false alarm);
- CPU time per stereo pair at the camera's resolution (detect both images as one batch, match,
  triangulate), median and p95, with the node's torch thread count;
- the horizontal error of the triangulated people against ground truth at 10 m altitude (points
  assigned to people one-to-one within ``GATE`` m, people cut by the image border included so that
  their points are not counted as false; the error and the share found over the people in view),
  median and p95, and the share of the people in view that got a point.

With ``--json`` the last line is one JSON object with every figure.
"""
import argparse
import json
import time

import numpy as np
import rospkg
import torch
from scipy.optimize import linear_sum_assignment

from safety_pipeline.core.detection import choose_backend, iou_matrix, make_detector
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


def stereo_errors(detector, matcher, scenes):
    """Per-pair times (ms) and horizontal errors (m) of the triangulated points."""
    times, errors, people, found, false_points = [], [], 0, 0, 0
    for scene in scenes:
        geometry = StereoGeometry.from_P(scene.camera.P(), scene.camera.P(right=True))
        start = time.perf_counter()
        left, right = detector.detect([scene.left, scene.right])
        pairs, lone_l, lone_r, disparities = matcher.match(geometry, scene.left, scene.right, left, right)
        # the camera pose in the map (z = 0 is the ground) for the height check, as the node has it from tf
        result = matcher.points(geometry, left, right, pairs, lone_l, lone_r, disparities, scene.T_map_optical)
        times.append(1000 * (time.perf_counter() - start))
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
    return np.array(times), np.array(errors), people, found, false_points


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--weights", default="", help="default: the package's models/person_detector.pt")
    parser.add_argument("--backend", default="", help="default: the backend of --weights (the node's ~backend)")
    parser.add_argument("--confidence", type=float, default=0.3, help="the node's ~confidence")
    parser.add_argument("--scenes", type=int, default=150, help="held-out scenes for the detection metrics")
    parser.add_argument("--stereo-scenes", type=int, default=60, help="held-out scenes at 10 m for the stereo error")
    parser.add_argument("--threads", type=int, default=2, help="torch threads (the node's ~threads)")
    parser.add_argument("--json", action="store_true", help="end with one JSON line of every figure")
    args = parser.parse_args(argv)
    args.backend, args.weights = choose_backend(
        args.backend, args.weights, f"{rospkg.RosPack().get_path('safety_pipeline')}/models/person_detector.pt")
    torch.set_num_threads(args.threads)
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
    matcher = StereoMatcher()
    stereo = [maker.make(EVAL_SEED_BASE + 500_000 + i, altitude=10.0) for i in range(args.stereo_scenes)]
    detector.detect([stereo[0].left, stereo[0].right])  # warm-up
    times, errors, people, found, false_points = stereo_errors(detector, matcher, stereo)
    width, height = stereo[0].camera.width, stereo[0].camera.height
    figures = dict(metrics, confidence=args.confidence,
                   stereo_pair_ms_median=float(np.median(times)), stereo_pair_ms_p95=float(np.percentile(times, 95)),
                   threads=args.threads, resolution=[width, height],
                   horizontal_error_m_median=float(np.median(errors)) if len(errors) else float("nan"),
                   horizontal_error_m_p95=float(np.percentile(errors, 95)) if len(errors) else float("nan"),
                   stereo_people=people, stereo_people_found=found, stereo_false_points=false_points)
    print(f"stereo pair {width}x{height} (detect + match + triangulate, {args.threads} torch threads): "
          f"median {figures['stereo_pair_ms_median']:.1f} ms  p95 {figures['stereo_pair_ms_p95']:.1f} ms  (target <= 40 ms)")
    print(f"horizontal error at 10 m altitude over {found} of {people} people in view "
          f"({false_points} points farther than {GATE} m from everyone): median "
          f"{figures['horizontal_error_m_median']:.3f} m  p95 {figures['horizontal_error_m_p95']:.3f} m  (target median <= 0.3 m)")
    if args.json:
        print(json.dumps(figures))
