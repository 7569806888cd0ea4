"""train_yolo: YOLOv8n trained from scratch on the builtin detector's training renders, exported to ONNX.

An accuracy anchor for the builtin detector: ultralytics' yolov8n.yaml, random weights, the same
renders and the same CPU budget as ``train_detector``, evaluated by ``eval_detector --weights
FILE.onnx`` on the same held-out renders. Two steps, each in the venv that has what it needs:

1. In the main venv (``scripts/train_yolo``, where the simulator renders): the scenes of
   ``train_detector`` (scene seeds ``seed * 1000003 + i`` for i below ``--scenes``, ground seeds
   1000-1039; never eval_detector's held-out ones), the last ``--val-scenes`` of them held out for
   ultralytics' own validation, written as an ultralytics dataset: ``--crops-per-scene`` random
   ``--crop`` px crops of each left image (``train_detector.crop``: half of them holding a person,
   random flips, people keep their pixel size) as images/{train,val}/*.png and labels/{train,val}/*.txt
   (``0 cx cy w h``, normalised), and data.yaml with one class, person.
2. In the tools venv .venv-yolo (``python -m safety_pipeline.tools.train_yolo``, started by step 1):
   yolov8n.yaml trained at imgsz ``--crop`` until ``--minutes`` of wall time, counted from the start
   of step 1, are spent (ultralytics' ``time``; its last validation and the export follow), then
   its best weights exported to ONNX at 640 by ``export_yolo.export``, to ``--output``, the
   ultralytics checkpoint beside it (``.pt``). The net is fully convolutional: trained on crops, it
   runs on whole 640x480 images, letterboxed into 640 at scale 1 by the onnx backend.

Why crops: on 2 CPU cores an iteration of 16 images takes 0.5-0.65 s at 192 px and 6-9 s at 640
(whole images, mosaics of 640 px), so the default budget holds about 2000 iterations on crops
against about 150 (2-3 passes over the renders) at 640. Seeded, with ultralytics' deterministic
mode, but the number of iterations in the budget depends on the host's speed, so runs differ.
"""
import argparse
import logging
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

REPO = Path(__file__).resolve().parents[3]
TOOLS_PYTHON = REPO / ".venv-yolo" / "bin" / "python"  # as scripts/export_yolo runs it
TRAIN, VAL = "train", "val"
EXPORT_SIZE = 640  # px: the camera's 640x480 images letterbox into it at scale 1


def yolo_labels(boxes, size):
    """Label lines of ``boxes`` (n, 4) x0, y0, x1, y1 in a ``size`` px square image: ``0 cx cy w h``
    normalised to [0, 1] (clipped to the image).

    The boxes stay in the package's convention, pixel centres on integers, which the net then
    learns and the onnx backend returns (eval_detector compares them with the renderer's boxes
    as they are). That is why the flips are made here by ``train_detector.crop`` (pixel p to
    size - 1 - p) and not by ultralytics (p to size - p, a pixel off in this convention).
    """
    x0, y0, x1, y1 = np.clip(np.asarray(boxes, float).reshape(-1, 4), 0, size).T / size
    centres, sizes = ((x0 + x1) / 2, (y0 + y1) / 2), (x1 - x0, y1 - y0)
    return [f"0 {cx:.6f} {cy:.6f} {w:.6f} {h:.6f}" for cx, cy, w, h in zip(*centres, *sizes) if w > 0 and h > 0]


def write_split(folder, split, scenes, crop_size, crops_per_scene, rng):
    """``crops_per_scene`` crops of each scene's left image as images/``split``/*.png and their
    labels/``split``/*.txt; the number of boxes labelled."""
    from safety_pipeline.tools.train_detector import crop  # the main venv's (so are the simulator's imports)
    (folder / "images" / split).mkdir(parents=True, exist_ok=True)
    (folder / "labels" / split).mkdir(parents=True, exist_ok=True)
    labelled = 0
    for index, scene in scenes:
        for k in range(crops_per_scene):
            # Every box is a label, the "ignore" people's too (cut by the image border or by the
            # crop, less than half of them inside): ultralytics has no ignore regions, and it keeps
            # the clipped boxes of the objects its own mosaic cuts. eval_detector counts a
            # detection on an ignore box neither as a hit nor as a false alarm, so learning them
            # costs nothing there, whereas dropping their boxes would teach "background" on
            # person pixels, and greying them out would paint patches that whole images never
            # show (inside the crop) and hide the parts of any neighbour overlapping them.
            image, boxes, _ignore = crop(rng, scene, crop_size)
            lines = yolo_labels(boxes, crop_size)
            name = f"{index:06d}_{k}"
            cv2.imwrite(str(folder / "images" / split / f"{name}.png"), image)
            (folder / "labels" / split / f"{name}.txt").write_text("".join(line + "\n" for line in lines))
            labelled += len(lines)
    return labelled


def write_dataset(folder, seed, scenes, val_scenes, crop_size, crops_per_scene):
    """Render train_detector's scenes and write them as an ultralytics dataset in ``folder``
    (see the module's step 1); returns the path of its data.yaml."""
    from safety_pipeline.tools.train_detector import TRAIN_GROUND_SEEDS
    from safety_pipeline.tools.detector_data import SceneMaker
    maker = SceneMaker(TRAIN_GROUND_SEEDS)
    rng = np.random.default_rng(seed)
    start = time.monotonic()
    for split, indices in ((TRAIN, range(scenes - val_scenes)), (VAL, range(scenes - val_scenes, scenes))):
        rendered = ((i, maker.make(seed * 1_000_003 + i)) for i in indices)  # train_detector's scene seeds
        labelled = write_split(folder, split, rendered, crop_size, crops_per_scene, rng)
        print(f"{split}: {len(indices)} scenes, {len(indices) * crops_per_scene} crops of {crop_size} px "
              f"({labelled} boxes) in {folder / 'images' / split}, {time.monotonic() - start:.0f} s",
              flush=True)
    data = folder / "data.yaml"
    data.write_text(f"path: {folder.absolute()}\ntrain: images/{TRAIN}\nval: images/{VAL}\nnames:\n  0: person\n")
    return data


def main(argv=None):
    """Step 1 (the main venv), then step 2 in the tools venv."""
    start = time.time()
    parser = argparse.ArgumentParser(prog="train_yolo", description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, required=True, help="the ONNX file to write (.onnx; the .pt beside it)")
    parser.add_argument("--seed", type=int, default=0, help="train_detector's --seed: scene seeds, crops, torch")
    parser.add_argument("--scenes", type=int, default=1000, help="train_detector's --scenes, validation included")
    parser.add_argument("--val-scenes", type=int, help="the last of --scenes, for ultralytics' validation "
                        "(default: a twentieth, 50 of 1000)")
    parser.add_argument("--crop", type=int, default=192, help="side of the square training crops (px), the imgsz")
    parser.add_argument("--crops-per-scene", type=int, default=4, help="crops written per scene")
    parser.add_argument("--minutes", type=float, default=20.0, help="wall-time budget (min), rendering included")
    parser.add_argument("--batch", type=int, default=16, help="crops per batch")
    parser.add_argument("--threads", type=int, default=2, help="torch CPU threads")
    parser.add_argument("--workdir", type=Path, help="keep the dataset and ultralytics' run folder here "
                        "(default: a temporary folder, removed at the end)")
    args = parser.parse_args(argv)
    if args.output.suffix != ".onnx":
        parser.error(f"--output {args.output}: the export is written to a .onnx file")
    if args.val_scenes is None:
        args.val_scenes = max(1, args.scenes // 20)
    if not 0 < args.val_scenes < args.scenes:
        parser.error(f"--val-scenes {args.val_scenes}: must be at least 1 and fewer than --scenes {args.scenes}")
    from safety_pipeline.sim.camera import StereoCamera
    shorter = min(StereoCamera().width, StereoCamera().height)
    if args.crop % 32 or not 0 < args.crop <= shorter:
        parser.error(f"--crop {args.crop}: must be a positive multiple of 32 (YOLOv8's largest stride) no larger "
                     f"than the image's shorter side ({shorter} px)")
    if args.workdir and args.workdir.exists() and any(args.workdir.iterdir()):
        parser.error(f"--workdir {args.workdir}: not empty (a dataset or run of an earlier training?)")
    if not os.access(TOOLS_PYTHON, os.X_OK):
        sys.exit(f"train_yolo: the tools venv {TOOLS_PYTHON.parent.parent} (ultralytics, its torch and "
                 f"torchvision) is missing: run 'make setup' in {REPO}")
    with tempfile.TemporaryDirectory() as temporary:
        folder = (args.workdir or Path(temporary)).absolute()
        data = write_dataset(folder / "dataset", args.seed, args.scenes, args.val_scenes, args.crop,
                             args.crops_per_scene)
        deadline = start + 60 * args.minutes
        if deadline <= time.time():
            sys.exit(f"train_yolo: rendering took {time.time() - start:.0f} s, all of --minutes {args.minutes}")
        # Only the package's own source on the path: the main venv's and ROS's packages stay out of the tools venv.
        env = dict(os.environ, PYTHONPATH=str(REPO / "src"))
        fit = [str(TOOLS_PYTHON), "-m", "safety_pipeline.tools.train_yolo", "--data", str(data), "--output",
               str(args.output.absolute()), "--deadline", str(deadline), "--imgsz", str(args.crop),
               "--batch", str(args.batch), "--seed", str(args.seed), "--threads", str(args.threads),
               "--project", str(folder / "runs")]
        sys.exit(subprocess.run(fit, env=env).returncode)


def fit_main(argv=None):
    """Step 2 (the tools venv): train, then export the best weights."""
    parser = argparse.ArgumentParser(prog="python -m safety_pipeline.tools.train_yolo",
                                     description="step 2 of train_yolo (see scripts/train_yolo)")
    parser.add_argument("--data", type=Path, required=True, help="the dataset's data.yaml")
    parser.add_argument("--output", type=Path, required=True, help="the ONNX file to write")
    parser.add_argument("--deadline", type=float, required=True, help="end of training, seconds since the epoch")
    parser.add_argument("--imgsz", type=int, required=True)
    parser.add_argument("--batch", type=int, required=True)
    parser.add_argument("--seed", type=int, required=True)
    parser.add_argument("--threads", type=int, required=True)
    parser.add_argument("--project", type=Path, required=True, help="ultralytics' run folder goes here")
    args = parser.parse_args(argv)
    from safety_pipeline.tools import export_yolo  # first: it keeps ultralytics offline and its settings in the venv
    import ultralytics.utils.torch_utils
    from ultralytics import YOLO
    from ultralytics.utils import LOGGER
    # ultralytics sets torch's threads to its NUM_THREADS (cores - 1) on the cpu
    ultralytics.utils.torch_utils.NUM_THREADS = args.threads
    yolo = YOLO("yolov8n.yaml", task="detect")  # the architecture only: the trainer builds it afresh for one class
    # The budget is counted from the start of step 1; ultralytics counts its ``time`` from the start
    # of its training loop, so it gets what is left then.
    def hours_left():
        return (args.deadline - time.time()) / 3600

    yolo.add_callback("on_train_start", lambda trainer: setattr(trainer.args, "time", hours_left()))
    yolo.train(
        data=str(args.data), imgsz=args.imgsz, batch=args.batch, time=hours_left(),
        # no loader workers (ultralytics' choice on the cpu anyway): the cores go to torch's threads
        device="cpu", workers=0, seed=args.seed, deterministic=True, pretrained=False,
        optimizer="AdamW", lr0=0.002,  # what ultralytics' "auto" picks for a short run of one class
        # An optimiser step every batch (ultralytics accumulates to 64 images): the default budget
        # holds only about 2000 batches of 16 crops (7-9 epochs of 3800), and one epoch each of
        # warm-up and of the mosaic-free end (ultralytics: 3 and 10, for its 100 epochs).
        nbs=args.batch, warmup_epochs=1, close_mosaic=1,
        # The crops are flipped by train_detector.crop (see yolo_labels); no zoom: people keep the
        # pixel size they have in whole images (the camera's altitudes, 5-30 m), as in train_detector.
        fliplr=0.0, scale=0.0,
        project=str(args.project), name="train", exist_ok=True, plots=False)
    best = Path(yolo.trainer.best)
    LOGGER.setLevel(logging.WARNING)  # the export's warnings, not its progress lines (which name a temporary folder)
    # Dynamic axes: the onnx backend then detects a stereo pair as one batch of two, about 5 % faster
    # than a static export's two runs (both letterbox into 640 px).
    name, shape = export_yolo.export(export_yolo.load_model(str(best), args.seed), args.output, EXPORT_SIZE,
                                     dynamic=True)
    shutil.copyfile(best, args.output.with_suffix(".pt"))
    print(f"wrote {args.output} ({name} {shape}) and {args.output.with_suffix('.pt')}", flush=True)


if __name__ == "__main__":
    fit_main()
