"""The backend chosen from the weights file (.onnx, ultralytics .pt, builtin checkpoint), checked
against a backend named beside it, and the errors for a file that fits no backend."""
import collections
import importlib.util
import io
import re
import zipfile

import numpy as np
import pytest
import torch

from safety_pipeline.core.detection import DetectorError, backend_of_weights, choose_backend, make_detector

from conftest import REPO
from onnx_models import yolo_model

BUILTIN = str(REPO / "models" / "person_detector.pt")
PREDICTIONS = np.zeros((7, 6), np.float32)  # [1, 7, 6]: YOLOv8 with the model's 3 classes


def checkpoint_pickling(path, module, name):
    """A torch.save file whose pickle names the class ``module.name``, as a checkpoint of a model of
    that class does (written without importing it: GLOBAL opcodes of protocol 2 are 'module\\nname\\n')."""
    buffer = io.BytesIO()
    torch.save({"model": collections.OrderedDict}, buffer)
    with zipfile.ZipFile(buffer) as source, zipfile.ZipFile(path, "w") as target:
        for item in source.infolist():
            data = source.read(item)
            if item.filename.endswith("/data.pkl"):
                data = data.replace(b"ccollections\nOrderedDict\n", f"c{module}\n{name}\n".encode())
            target.writestr(item, data)
    return path


@pytest.fixture
def onnx_weights(tmp_path):
    return str(yolo_model(tmp_path / "model.onnx", PREDICTIONS))


@pytest.fixture
def ultralytics_weights(tmp_path):
    return str(checkpoint_pickling(tmp_path / "yolov8m.pt", "ultralytics.nn.tasks", "DetectionModel"))


def test_the_backend_follows_the_file(onnx_weights, ultralytics_weights):
    assert backend_of_weights(onnx_weights) == "onnx"
    assert backend_of_weights(BUILTIN) == "builtin"
    assert backend_of_weights(ultralytics_weights) == "ultralytics"


def test_a_file_that_fits_no_backend_is_named_with_what_was_found(tmp_path):
    config = tmp_path / "detector.yaml"
    config.write_text("backend: onnx\n")
    with pytest.raises(DetectorError, match=rf"{re.escape(str(config))}: suffix \.yaml fits no backend; expected builtin: .*\.pt.*"
                                            rf"onnx: .*\.onnx.*ultralytics: .*\.pt"):
        backend_of_weights(str(config))
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(b"not a model")
    with pytest.raises(DetectorError, match=rf"{re.escape(str(garbage))} is not a torch checkpoint"):
        backend_of_weights(str(garbage))
    yolov5 = checkpoint_pickling(tmp_path / "yolov5s.pt", "models.yolo", "DetectionModel")
    with pytest.raises(DetectorError, match=rf"{re.escape(str(yolov5))} pickles models\.yolo\.DetectionModel: neither a builtin "
                                            rf"checkpoint .* nor an ultralytics checkpoint .*export\.py --include onnx"):
        backend_of_weights(str(yolov5))
    with pytest.raises(DetectorError, match="does not exist"):
        backend_of_weights(str(tmp_path / "missing.onnx"))


def test_no_weights_is_the_builtin_checkpoint_and_other_backends_need_weights():
    assert choose_backend("", "", BUILTIN) == ("builtin", BUILTIN)
    assert choose_backend("builtin", "", BUILTIN) == ("builtin", BUILTIN)
    for backend, suffix in (("onnx", ".onnx"), ("ultralytics", ".pt")):
        with pytest.raises(DetectorError, match=rf"backend {backend} needs weights: .*\{suffix}"):
            choose_backend(backend, "", BUILTIN)


def test_a_named_backend_must_fit_the_weights(onnx_weights, ultralytics_weights):
    assert choose_backend("", onnx_weights, BUILTIN) == ("onnx", onnx_weights)
    assert choose_backend("onnx", onnx_weights, BUILTIN) == ("onnx", onnx_weights)
    assert choose_backend("ultralytics", ultralytics_weights, BUILTIN) == ("ultralytics", ultralytics_weights)
    for backend, weights, found in (("builtin", onnx_weights, "onnx"), ("onnx", BUILTIN, "builtin"),
                                    ("ultralytics", BUILTIN, "builtin"), ("builtin", ultralytics_weights, "ultralytics")):
        with pytest.raises(DetectorError, match=rf"backend {backend} does not fit weights {re.escape(weights)}, which is .*, "
                                                rf"for backend {found}; leave backend empty"):
            choose_backend(backend, weights, BUILTIN)


def test_the_chosen_backend_builds_its_detector(onnx_weights):
    detector = make_detector(*choose_backend("", onnx_weights, BUILTIN), classes=[0])
    assert detector.layout == "yolov8" and detector.names == ["person", "car", "bike"]
    assert len(detector.detect([np.zeros((48, 64, 3), np.uint8)])[0]) == 0
    builtin = make_detector(*choose_backend("", BUILTIN, BUILTIN))
    assert builtin.names == ["person"]


@pytest.mark.skipif(importlib.util.find_spec("ultralytics") is not None, reason="ultralytics is installed here")
def test_an_ultralytics_checkpoint_without_the_package_says_what_to_install(ultralytics_weights):
    with pytest.raises(DetectorError, match="pip install ultralytics"):
        make_detector(*choose_backend("", ultralytics_weights, BUILTIN))
