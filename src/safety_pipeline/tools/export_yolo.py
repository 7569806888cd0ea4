"""export_yolo: an ultralytics YOLO detection model to ONNX, for the onnx backend.

Runs in the tools venv ``.venv-yolo`` (requirements-yolo.txt) through ``scripts/export_yolo``, and
imports only the standard library, ultralytics, torch and onnx there::

    scripts/export_yolo MODEL --out FILE.onnx [--imgsz 640] [--dynamic] [--seed 0]
        [--calibrate IMAGE ...] [--save-pt FILE.pt]
        [--predict IMAGE --json OUT.json [--conf 0.3] [--iou 0.5] [--classes 0 ...] [--max-det 300]]

MODEL is an ultralytics checkpoint (``.pt``, such as the authors' yolov8m.pt) or a model config
(``yolov8n.yaml``: ultralytics' own config by name, or a config file), built with torch seeded
from ``--seed`` and random weights; ``--calibrate IMAGE ...`` then calibrates that random network
on the images (:func:`calibrate`), so that its scores and boxes vary with them. Nothing is
downloaded. ``--dynamic`` exports dynamic batch, height and width axes; ``--save-pt`` also saves
the model as an ultralytics checkpoint. The export's path and its output shape are printed
(``yolov8n.onnx: output0 [1, 84, 8400]``).

``--predict`` runs ultralytics' own predict (its AutoBackend on the written ONNX) on IMAGE and
writes its boxes to ``--json``: ``xyxy`` in image pixels, ``scores``, ``classes``, best first. The
image is letterboxed into the ``--imgsz`` square (``rect=False``) as the onnx backend does it
(ultralytics would letterbox a dynamic export to the nearest stride multiple instead), so that
both run the same network on the same input.
"""
import argparse
import contextlib
import json
import logging
import os
import shutil
import sys
import tempfile
from pathlib import Path

# The tools venv keeps ultralytics' settings file (by default ~/.config/Ultralytics) and never goes online.
os.environ.setdefault("YOLO_CONFIG_DIR", sys.prefix)
os.environ.setdefault("YOLO_OFFLINE", "1")
os.environ.setdefault("YOLO_AUTOINSTALL", "false")

CONFIG_SUFFIXES = (".yaml", ".yml")


def letterboxed(paths, imgsz):
    """The images at ``paths`` letterboxed into the ``imgsz`` square as ultralytics' predict does it:
    a tensor (n, 3, imgsz, imgsz), RGB in [0, 1]."""
    import torch
    from ultralytics.data.augment import LetterBox
    from ultralytics.utils.patches import imread
    images = []
    for path in paths:
        image = imread(str(path)) if Path(path).is_file() else None
        if image is None:
            raise SystemExit(f"export_yolo: image {path} does not exist or cannot be read")
        bgr = torch.from_numpy(LetterBox((imgsz, imgsz))(image=image).copy())
        images.append(bgr.flip(2).permute(2, 0, 1).float() / 255)
    return torch.stack(images)


def calibrate(model, images):
    """Standardise every convolution's output of ``model`` (an ultralytics DetectionModel of random
    weights) on ``images`` (n, 3, h, w), so that its scores and boxes vary with those images.

    Freshly initialised, each layer shrinks its input (PyTorch's default convolution init keeps a
    third of the variance) and the batch norms' running statistics (mean 0, variance 1) do not undo
    it: the head sees almost nothing of the image, every anchor of a stride gets the same scores
    (those of ultralytics' prior class bias, 1e-5 to 1e-4) and a box 15 strides wide. Calibrated,
    the batch norms hold the statistics of their input on ``images`` and the head's last
    convolutions, which have none, are scaled to unit variance around their own bias (the prior),
    as a data-dependent initialisation does (the weights stay random). A random network's gain
    depends on the kind of image: calibrated on noise, it saturates on a smooth image, so it is
    calibrated on the images it is run on.
    """
    import torch
    norms = [m for m in model.modules() if isinstance(m, torch.nn.BatchNorm2d)]
    momenta = [m.momentum for m in norms]
    for norm in norms:
        norm.reset_running_stats()
        norm.momentum = None  # a cumulative average over the calibration batch
    model.train()
    with torch.no_grad():
        model(images)
    for norm, momentum in zip(norms, momenta):
        norm.momentum = momentum
    model.eval()
    last = [s[-1] for s in model.model[-1].modules() if isinstance(s, torch.nn.Sequential)
            and isinstance(s[-1], torch.nn.Conv2d)]
    outputs = {}
    hooks = [conv.register_forward_hook(lambda conv, _, y: outputs.__setitem__(conv, y - conv.bias[:, None, None]))
             for conv in last]
    with torch.no_grad():
        model(images)
        for conv in last:
            mean, std = outputs[conv].mean(dim=(0, 2, 3)), outputs[conv].std(dim=(0, 2, 3))
            conv.weight /= std[:, None, None, None]
            conv.bias -= mean / std
    for hook in hooks:
        hook.remove()


def load_model(name, seed):
    """The ultralytics YOLO of ``name``: a ``.pt`` checkpoint, or a config built with torch seeded."""
    import torch
    from ultralytics import YOLO
    path = Path(name)
    if path.suffix.lower() in CONFIG_SUFFIXES:
        torch.manual_seed(seed)
        try:
            return YOLO(name, task="detect")
        except FileNotFoundError as error:
            raise SystemExit(f"export_yolo: model config {name} not found: {error}") from None
    if path.suffix.lower() != ".pt":
        raise SystemExit(f"export_yolo: MODEL {name} is neither an ultralytics checkpoint (.pt) nor a model config "
                         f"(.yaml, e.g. yolov8n.yaml)")
    if not path.is_file():
        raise SystemExit(f"export_yolo: checkpoint {name} does not exist (nothing is downloaded)")
    try:
        return YOLO(str(path), task="detect")
    except Exception as error:  # not an ultralytics checkpoint, or not a detection model
        raise SystemExit(f"export_yolo: {name} cannot be loaded by ultralytics: {error}") from None


def export(yolo, out, imgsz, dynamic):
    """Write ``yolo``'s ONNX export to ``out``; its output's name and shape (a dynamic axis by name)."""
    import onnx
    target = Path(out).absolute()
    with tempfile.TemporaryDirectory() as folder, contextlib.chdir(folder):
        # ultralytics writes the export beside the checkpoint, or a config's into the working folder
        yolo.model.pt_path = str(Path(folder) / "model.pt")
        written = yolo.export(format="onnx", imgsz=imgsz, dynamic=dynamic, device="cpu")
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(written, target)
    output = onnx.load(str(out), load_external_data=False).graph.output[0]
    return output.name, [d.dim_param or d.dim_value for d in output.type.tensor_type.shape.dim]


def predict(onnx_path, image, imgsz, conf, iou, classes, max_det):
    """ultralytics' detections on ``image`` through the ONNX export ``onnx_path`` (the image's
    ``width`` and ``height``, ``xyxy``, ``scores``, ``classes``)."""
    from ultralytics import YOLO
    if not Path(image).is_file():
        raise SystemExit(f"export_yolo: image {image} does not exist")
    result = YOLO(str(onnx_path), task="detect").predict(
        str(image), imgsz=imgsz, rect=False, conf=conf, iou=iou, classes=classes, max_det=max_det, device="cpu",
        save=False, verbose=False)[0]
    boxes = result.boxes
    return {"image": str(image), "onnx": str(onnx_path), "width": result.orig_shape[1], "height": result.orig_shape[0],
            "xyxy": boxes.xyxy.tolist(), "scores": boxes.conf.tolist(), "classes": [int(c) for c in boxes.cls.tolist()]}


def main(argv=None):
    parser = argparse.ArgumentParser(prog="export_yolo", description=__doc__.splitlines()[0])
    parser.add_argument("model", metavar="MODEL",
                        help="an ultralytics checkpoint (.pt) or a model config (yolov8n.yaml)")
    parser.add_argument("--out", type=Path, required=True, help="the ONNX file to write")
    parser.add_argument("--imgsz", type=int, default=640, help="input side (px) of the export")
    parser.add_argument("--dynamic", action="store_true", help="dynamic batch, height and width axes")
    parser.add_argument("--seed", type=int, default=0, help="torch seed of the random weights of a config")
    parser.add_argument("--calibrate", type=Path, nargs="+", metavar="IMAGE",
                        help="calibrate a config's random network on these images, so that its scores vary with them")
    parser.add_argument("--save-pt", type=Path, help="also save the model as an ultralytics checkpoint (.pt)")
    parser.add_argument("--predict", type=Path, metavar="IMAGE",
                        help="run ultralytics' predict on IMAGE through the export")
    parser.add_argument("--json", type=Path, help="where --predict writes its boxes")
    parser.add_argument("--conf", type=float, default=0.3, help="--predict's confidence (the node's default)")
    parser.add_argument("--iou", type=float, default=0.5, help="--predict's NMS IoU (the node's default)")
    parser.add_argument("--classes", type=int, nargs="*", help="--predict's class ids kept (none given: all)")
    parser.add_argument("--max-det", type=int, default=300, help="--predict's boxes per image")
    args = parser.parse_args(argv)
    if (args.predict is None) != (args.json is None):
        parser.error("--predict IMAGE and --json OUT.json go together")
    if args.calibrate and Path(args.model).suffix.lower() not in CONFIG_SUFFIXES:
        parser.error("--calibrate is for a model built from a config: a checkpoint's weights are exported as they are")
    if args.out.suffix != ".onnx":
        parser.error(f"--out {args.out}: the export is written to a .onnx file")
    from ultralytics.utils import LOGGER
    LOGGER.setLevel(logging.WARNING)  # its warnings, not its progress lines (which name a temporary folder)
    yolo = load_model(args.model, args.seed)
    if args.calibrate:
        calibrate(yolo.model, letterboxed(args.calibrate, args.imgsz))
    if args.save_pt:
        args.save_pt.parent.mkdir(parents=True, exist_ok=True)
        yolo.save(args.save_pt)
    name, shape = export(yolo, args.out, args.imgsz, args.dynamic)
    print(f"{args.out}: {name} {shape}")
    if args.predict:
        found = predict(args.out, args.predict, args.imgsz, args.conf, args.iou, args.classes or None, args.max_det)
        args.json.write_text(json.dumps(found))
        print(f"{args.json}: {len(found['scores'])} boxes on {args.predict}")


if __name__ == "__main__":
    main()
