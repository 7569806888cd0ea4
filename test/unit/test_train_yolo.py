"""train_yolo's dataset: each crop of train_detector's scenes (its scene seeds and ground textures,
the last scenes as the validation split) is written as it is, with a label line per box of the crop
(the "ignore" people's too) in normalised centre and size, which gives the boxes back in pixels."""
import cv2
import numpy as np

from safety_pipeline.tools.detector_data import SceneMaker
from safety_pipeline.tools.train_detector import TRAIN_GROUND_SEEDS, crop
from safety_pipeline.tools.train_yolo import write_dataset, yolo_labels

SIZE = 192


def boxes_of(label_file):
    """The pixel corners (n, 4) of a label file's lines, after checking that each is class 0."""
    rows = np.array([line.split() for line in label_file.read_text().splitlines()], float).reshape(-1, 5)
    assert (rows[:, 0] == 0).all()
    cx, cy, w, h = rows[:, 1:].T * SIZE
    return np.column_stack([cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2])


def test_labels_are_normalised_centre_and_size_clipped_to_the_image():
    boxes = np.array([[10.0, 20.0, 30.0, 60.0], [-4.0, 90.0, 6.0, 100.0], [120.0, 0.0, 130.0, 5.0]])
    assert yolo_labels(boxes, 100) == ["0 0.200000 0.400000 0.200000 0.400000",
                                       "0 0.030000 0.950000 0.060000 0.100000"]  # the last is outside


def test_the_dataset_holds_train_detectors_scenes_and_every_box_of_each_crop(tmp_path):
    scenes, val_scenes, crops = 4, 1, 3
    data = write_dataset(tmp_path, 0, scenes, val_scenes, SIZE, crops)
    text = data.read_text()
    assert f"path: {tmp_path}" in text and "train: images/train" in text and "val: images/val" in text
    assert text.endswith("names:\n  0: person\n")
    # the same scenes (train_detector's seeds: seed * 1000003 + i, its ground textures) and crops again
    maker, rng = SceneMaker(TRAIN_GROUND_SEEDS), np.random.default_rng(0)
    ignored = labelled = 0
    for i in range(scenes):
        scene = maker.make(i)
        split = "val" if i >= scenes - val_scenes else "train"
        for k in range(crops):
            image, boxes, ignore = crop(rng, scene, SIZE)
            name = f"{i:06d}_{k}"
            assert np.array_equal(cv2.imread(str(tmp_path / "images" / split / f"{name}.png")), image)
            written = boxes_of(tmp_path / "labels" / split / f"{name}.txt")
            np.testing.assert_allclose(written, np.clip(boxes, 0, SIZE), atol=1e-3)
            ignored += int(ignore.sum())
            labelled += len(written)
    assert ignored > 0 and labelled > 3 * ignored  # the ignore boxes are labels too, among many others
    assert len(list((tmp_path / "images" / "train").iterdir())) == (scenes - val_scenes) * crops
    assert len(list((tmp_path / "images" / "val").iterdir())) == val_scenes * crops
