"""train_detector: trains the builtin person detector on seeded renders of the embedded simulator.

Renders ``--scenes`` training scenes (:mod:`.detector_data`, scene seeds from ``--seed``, ground
seeds 1000-1039; the evaluation uses others), then trains :class:`CentreNet` on random square
crops of ``--crop`` px (half of them holding a person, random flips) with the CenterNet losses: a
focal loss on the centre heatmap (Gaussian targets, no loss inside "ignore" boxes) and L1 and GIoU
losses on the centre offset and log box size around each person's centre cell. AdamW with a
one-cycle schedule, a fixed number of iterations (reproducible for a seed on a given thread
count), then the weights (state dict plus the recipe) are written to ``--output``.
"""
import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch
from torch.nn import functional as F

from safety_pipeline.core.detect_net import STRIDE, CentreNet
from safety_pipeline.core.detection import box_area
from safety_pipeline.tools.detector_data import SceneMaker, visible_box

TRAIN_GROUND_SEEDS = range(1000, 1040)
REGRESSION_HEAT = 0.3  # Gaussian level down to which a person's cells learn its box
GIOU_WEIGHT = 2.0


def targets(boxes, ignore, size):
    """Heatmap (1, s, s), its weight (1, s, s), regression (4, s, s) and its weight (1, s, s).

    Cell (i, j) of the stride-4 output is centred on pixel (4 i, 4 j) (the network's receptive
    field centres), so a person's heat peak is the cell nearest to its centre. Its offset and log
    size are learnt at every cell of its Gaussian down to REGRESSION_HEAT (each cell its own offset
    to the centre; a cell shared by two people goes to the one whose Gaussian is higher there),
    weighted by the Gaussian and normalised per person, so every person counts once however large,
    and a peak a cell or two off still decodes to the right box (TTFNet, Liu et al. 2020).
    """
    s = size // STRIDE
    heat, weight = np.zeros((s, s), np.float32), np.ones((s, s), np.float32)
    reg = np.zeros((4, s, s), np.float32)
    owner, owner_heat = np.full((s, s), -1), np.zeros((s, s), np.float32)
    ys, xs = np.mgrid[0:s, 0:s].astype(np.float32)
    for k, ((x0, y0, x1, y1), skip) in enumerate(zip(boxes / STRIDE, ignore)):
        if skip:
            weight[max(int(np.floor(y0)), 0):int(np.ceil(y1)) + 1, max(int(np.floor(x0)), 0):int(np.ceil(x1)) + 1] = 0.0
            continue
        cx, cy, w, h = (x0 + x1) / 2, (y0 + y1) / 2, max(x1 - x0, 0.25), max(y1 - y0, 0.25)
        ix, iy = int(round(cx)), int(round(cy))
        if not (0 <= ix < s and 0 <= iy < s):
            continue
        sigma = max(0.6, np.sqrt(w * h) / 6.0)
        gaussian = np.exp(-((xs - cx) ** 2 + (ys - cy) ** 2) / (2 * sigma ** 2))
        gaussian[iy, ix] = 1.0
        heat = np.maximum(heat, gaussian)
        share = gaussian.copy()  # the regression region: the Gaussian's core, at least the 3x3 around the peak
        around = np.s_[max(iy - 1, 0):iy + 2, max(ix - 1, 0):ix + 2]
        share[around] = np.maximum(share[around], REGRESSION_HEAT)
        mine = (share >= REGRESSION_HEAT) & (share > owner_heat)
        owner[mine], owner_heat[mine] = k, share[mine]
        reg[:, mine] = np.stack([cx - xs[mine], cy - ys[mine], np.full(mine.sum(), np.log(w)), np.full(mine.sum(), np.log(h))])
    mask = np.zeros((s, s), np.float32)
    for k in np.unique(owner[owner >= 0]):
        cells = owner == k
        mask[cells] = owner_heat[cells] / owner_heat[cells].sum()
    return heat[None], weight[None], reg, mask[None]


def _boxes(reg):
    """(N, 4, s, s) offsets to the centre and log sizes, in cells -> corners relative to each cell."""
    half = torch.exp(reg[:, 2:].clamp(-3.0, 5.0)) / 2
    return torch.cat([reg[:, :2] - half, reg[:, :2] + half], dim=1)


def giou(a, b):
    """Generalised IoU of corner boxes (N, 4, ...) elementwise."""
    lt, rb = torch.max(a[:, :2], b[:, :2]), torch.min(a[:, 2:], b[:, 2:])
    inter = (rb - lt).clamp(min=0).prod(dim=1)
    area = lambda x: (x[:, 2:] - x[:, :2]).clamp(min=0).prod(dim=1)
    union = area(a) + area(b) - inter
    hull = (torch.max(a[:, 2:], b[:, 2:]) - torch.min(a[:, :2], b[:, :2])).prod(dim=1)
    return inter / union.clamp(min=1e-6) - (hull - union) / hull.clamp(min=1e-6)


def losses(output, heat, weight, reg, mask):
    """CenterNet focal loss on the heatmap; L1 on offsets and log sizes and a GIoU loss on the
    decoded boxes, each weighted by ``mask`` (one unit per person)."""
    p = torch.sigmoid(output[:, :1]).clamp(1e-4, 1 - 1e-4)
    positive = heat.eq(1.0).float()
    pos = -torch.log(p) * (1 - p) ** 2 * positive
    neg = -torch.log(1 - p) * p ** 2 * (1 - heat) ** 4 * (1 - positive) * weight
    count = positive.sum().clamp(min=1.0)
    focal = (pos.sum() + neg.sum()) / count
    l1 = (F.l1_loss(output[:, 1:], reg, reduction="none") * mask).sum() / count
    box = ((1 - giou(_boxes(output[:, 1:]), _boxes(reg))) * mask[:, 0]).sum() / count
    return focal, l1, box


def crop(rng, scene, size):
    """A random ``size`` x ``size`` window of the left image (half of the time one holding a
    person, somewhere within the middle 80 % of the window)."""
    h, w = scene.left.shape[:2]
    real = np.flatnonzero(~scene.ignore)
    if real.size and rng.random() < 0.5:
        b = scene.boxes[rng.choice(real)]
        cx, cy = (b[:2] + b[2:]) / 2 + rng.uniform(-0.4, 0.4, 2) * size
        x0, y0 = int(np.clip(cx - size / 2, 0, w - size)), int(np.clip(cy - size / 2, 0, h - size))
    else:
        x0, y0 = int(rng.integers(0, w - size + 1)), int(rng.integers(0, h - size + 1))
    image = scene.left[y0:y0 + size, x0:x0 + size]
    boxes = scene.boxes - [x0, y0, x0, y0]
    overlapping = (boxes[:, 2] > 0) & (boxes[:, 0] < size) & (boxes[:, 3] > 0) & (boxes[:, 1] < size)
    for k in np.flatnonzero(overlapping & ((boxes[:, :2] < 0) | (boxes[:, 2:] > size)).any(axis=1)):
        # cut by the crop: the box of its solids' part inside (as the scene's boxes at the image border)
        boxes[k] = visible_box(scene.outlines[k], (x0, y0, x0 + size, y0 + size)) - [x0, y0, x0, y0]
    inside = overlapping & (box_area(boxes) > 0)  # NaN boxes (nothing inside) compare False
    ignore = scene.ignore | (box_area(boxes) < 0.5 * box_area(scene.boxes))
    boxes, ignore = boxes[inside], ignore[inside]
    # Flips: box coordinates put pixel centres on integers (the renderer's K), so pixel p -> size - 1 - p.
    last = size - 1
    if rng.random() < 0.5:
        image, boxes = image[:, ::-1], np.column_stack([last - boxes[:, 2], boxes[:, 1], last - boxes[:, 0], boxes[:, 3]])
    if rng.random() < 0.5:
        image, boxes = image[::-1], np.column_stack([boxes[:, 0], last - boxes[:, 3], boxes[:, 2], last - boxes[:, 1]])
    return np.ascontiguousarray(image), boxes, ignore


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, required=True, help="weights file to write (.pt)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--scenes", type=int, default=1000)
    parser.add_argument("--iterations", type=int, default=15000)
    parser.add_argument("--batch", type=int, default=8)
    parser.add_argument("--crop", type=int, default=192, help="side of the square training crops (px)")
    parser.add_argument("--lr", type=float, default=3e-3)
    parser.add_argument("--width", type=int, default=32, help="CentreNet channels at stride 4")
    parser.add_argument("--threads", type=int, default=2, help="torch CPU threads")
    args = parser.parse_args(argv)
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    start = time.monotonic()

    maker = SceneMaker(TRAIN_GROUND_SEEDS)
    shorter = min(maker.camera.width, maker.camera.height)
    if args.crop % 8 or not 0 < args.crop <= shorter:  # the net needs sides divisible by 8
        parser.error(f"--crop {args.crop}: must be a positive multiple of 8 no larger than the image's "
                     f"shorter side ({shorter} px)")
    scenes = [maker.make(args.seed * 1_000_003 + i) for i in range(args.scenes)]
    people = sum(int((~s.ignore).sum()) for s in scenes)
    print(f"rendered {len(scenes)} scenes ({people} people) in {time.monotonic() - start:.0f} s", flush=True)
    del maker

    model = CentreNet(args.width)
    optimiser = torch.optim.AdamW(model.parameters(), lr=args.lr, weight_decay=1e-4)
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimiser, args.lr, total_steps=args.iterations, pct_start=0.05)
    model.train()
    running = None
    for step in range(1, args.iterations + 1):
        batch = [crop(rng, scenes[rng.integers(len(scenes))], args.crop) for _ in range(args.batch)]
        images = torch.from_numpy(np.stack([b[0] for b in batch])).permute(0, 3, 1, 2).float() / 255.0
        maps = [torch.from_numpy(np.stack(t)) for t in zip(*(targets(b[1], b[2], args.crop) for b in batch))]
        focal, l1, box = losses(model(images), *maps)
        optimiser.zero_grad()
        (focal + l1 + GIOU_WEIGHT * box).backward()
        optimiser.step()
        schedule.step()
        value = np.array([focal.item(), l1.item(), box.item()])
        running = value if running is None else 0.98 * running + 0.02 * value
        if step % 100 == 0 or step == args.iterations:
            print(f"step {step}/{args.iterations}  focal {running[0]:.3f}  l1 {running[1]:.3f}  giou {running[2]:.3f}  "
                  f"{time.monotonic() - start:.0f} s", flush=True)
        if step % 1000 == 0 or step == args.iterations:  # a checkpoint survives an interrupted run
            recipe = save(args, model, people, start, running, step)
    print(f"wrote {args.output}: {json.dumps(recipe)}", flush=True)


def save(args, model, people, start, running, step):
    recipe = {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()}
    recipe.update(train_ground_seeds=[TRAIN_GROUND_SEEDS.start, TRAIN_GROUND_SEEDS.stop - 1], people=people,
                  steps_done=step, seconds=round(time.monotonic() - start), final_focal=float(running[0]),
                  final_l1=float(running[1]), final_giou=float(running[2]), torch=str(torch.__version__))
    args.output.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"state_dict": model.state_dict(), "width": model.width, "classes": ["person"], "recipe": recipe},
               args.output)
    return recipe
