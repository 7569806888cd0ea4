"""The builtin detector's training: crops with flips keep each box on its person, the targets put
the heat peak and the box where the person is, the losses vanish on a perfect prediction, and a
short run writes a checkpoint that the builtin detector loads."""
from types import SimpleNamespace

import cv2
import numpy as np
import pytest
import torch

from safety_pipeline.core.detect_net import STRIDE
from safety_pipeline.core.detection import make_detector
from safety_pipeline.tools.train_detector import _boxes, crop, losses, main, targets


def scene_with_people(boxes, diagonal=None):
    """A grey 640x480 image with each box (pixel centres on integers, inclusive) painted white, and
    optionally a ``diagonal`` person: a convex polygon (k, 2), painted white too."""
    left = np.full((480, 640, 3), 90, np.uint8)
    outlines = []
    for x0, y0, x1, y1 in boxes:
        left[y0:y1 + 1, x0:x1 + 1] = 255
        outlines.append([np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], np.float32)])
    if diagonal is not None:
        cv2.fillConvexPoly(left, np.round(diagonal).astype(np.int32), (255, 255, 255))
        outlines.append([np.asarray(diagonal, np.float32)])
        boxes = list(boxes) + [np.concatenate([diagonal.min(0), diagonal.max(0)])]
    return SimpleNamespace(left=left, boxes=np.asarray(boxes, float), outlines=outlines, ignore=np.zeros(len(boxes), bool))


def test_crops_and_flips_keep_every_box_on_its_person():
    scene = scene_with_people([(100, 200, 111, 219), (300, 50, 305, 58), (500, 400, 529, 449)])
    rng = np.random.default_rng(3)
    seen = 0
    for _ in range(200):
        image, boxes, ignore = crop(rng, scene, 160)
        assert image.shape == (160, 160, 3)
        white = image[..., 0] == 255
        for (x0, y0, x1, y1), skip in zip(boxes.astype(int), ignore):
            if skip:
                continue
            seen += 1
            x0, y0 = max(x0, 0), max(y0, 0)  # a border-clipped box ends at -1 once flipped
            inside = white[y0:y1 + 1, x0:x1 + 1]
            assert inside.all(), "the box holds pixels that are not the person's"
            # a grey ring just outside the box (where the crop has one): the box is not too small
            ring = white[max(y0 - 1, 0):y1 + 2, max(x0 - 1, 0):x1 + 2].sum()
            assert ring == inside.size, "the person reaches outside its box"
    assert seen > 100  # half of the crops hold a person


def test_a_person_cut_by_the_crop_gets_the_box_of_its_part_inside():
    # A person lying across the crop's border (an oblique view): the crop's box must be the box of
    # its pixels inside the crop, not its whole box clipped (which would cover empty ground).
    diagonal = np.array([[300.0, 200.0], [310.0, 195.0], [370.0, 285.0], [360.0, 290.0]])
    scene = scene_with_people([], diagonal)
    rng = np.random.default_rng(5)
    cut = 0
    for _ in range(300):
        image, boxes, ignore = crop(rng, scene, 96)
        white = np.argwhere(image[..., 0] == 255)
        if len(boxes) == 0 or len(white) < 20 or len(white) == int(np.sum(scene.left[..., 0] == 255)):
            continue  # the person is not in the crop, or barely, or whole
        cut += 1
        (y0, x0), (y1, x1) = white.min(0), white.max(0)
        if boxes[0, 0] > boxes[0, 2]:  # flipped: compare in the flipped frame
            boxes[0] = boxes[0, [2, 1, 0, 3]]
        np.testing.assert_allclose(np.sort(boxes[0, [0, 2]]), [x0, x1], atol=1.5)
        np.testing.assert_allclose(np.sort(boxes[0, [1, 3]]), [y0, y1], atol=1.5)
    assert cut >= 20


def test_targets_put_the_peak_and_the_box_on_the_person():
    box = np.array([[40.0, 60.0, 52.0, 80.0]])  # centre (46, 70) px = cell (11.5, 17.5)
    heat, weight, reg, mask = targets(box, np.array([False]), 128)
    assert heat.shape == (1, 32, 32) and reg.shape == (4, 32, 32)
    iy, ix = np.unravel_index(np.argmax(heat[0]), heat[0].shape)
    assert heat[0, iy, ix] == 1.0 and (abs(ix - 11.5), abs(iy - 17.5)) == (0.5, 0.5)
    assert np.isclose(mask.sum(), 1.0)  # one unit per person
    # every cell that learns the box decodes to the same box
    decoded = _boxes(torch.from_numpy(reg[None]))[0].numpy()
    cells = mask[0] > 0
    assert cells.sum() >= 9
    ys, xs = np.nonzero(cells)
    corners = decoded[:, cells] + np.stack([xs, ys, xs, ys])
    assert np.allclose(corners * STRIDE, box.T, atol=1e-3)
    assert weight.min() == 1.0


def test_ignore_boxes_get_no_loss_and_no_peak():
    heat, weight, reg, mask = targets(np.array([[10.0, 10.0, 30.0, 30.0]]), np.array([True]), 64)
    assert heat.max() == 0.0 and mask.max() == 0.0
    assert weight[0, 2:8, 2:8].max() == 0.0 and weight[0, 12:, 12:].min() == 1.0


def test_losses_vanish_on_a_perfect_prediction_and_not_on_a_shifted_box():
    heat, weight, reg, mask = (torch.from_numpy(t[None]) for t in
                               targets(np.array([[40.0, 60.0, 52.0, 80.0]]), np.array([False]), 128))
    logit = torch.logit(heat.clamp(1e-4, 1 - 1e-4))
    _, l1, box = losses(torch.cat([logit, reg], dim=1), heat, weight, reg, mask)
    assert l1.item() < 1e-6 and box.item() < 1e-6
    shifted = reg.clone()
    shifted[:, 0] += 0.5  # half a cell to the right
    _, l1, box = losses(torch.cat([logit, shifted], dim=1), heat, weight, reg, mask)
    assert l1.item() > 0.4 and box.item() > 0.05


def test_a_short_run_writes_a_checkpoint_the_builtin_detector_loads(tmp_path):
    out = tmp_path / "tiny.pt"
    main(["--output", str(out), "--scenes", "2", "--iterations", "40", "--batch", "2", "--crop", "64",
          "--width", "8", "--threads", "1"])
    checkpoint = torch.load(out, weights_only=True)
    assert checkpoint["recipe"]["steps_done"] == 40 and checkpoint["recipe"]["crop"] == 64
    boxes = make_detector("builtin", out, confidence=0.5).detect([np.zeros((48, 64, 3), np.uint8)])
    assert len(boxes) == 1



@pytest.mark.parametrize("size", ["100", "512", "0"])
def test_a_bad_crop_stops_the_run_naming_it(tmp_path, capsys, size):
    with pytest.raises(SystemExit):
        main(["--output", str(tmp_path / "never.pt"), "--crop", size])
    assert f"--crop {size}: must be a positive multiple of 8" in capsys.readouterr().err
    assert not (tmp_path / "never.pt").exists()
