"""ONNX models built in the tests: a graph whose output is a constant YOLO head output."""
import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper


def yolo_model(path, predictions, names="{0: 'person', 1: 'car', 2: 'bike'}", dtype=TensorProto.FLOAT,
               input_shape=(1, 3, 64, 64), output_shape=None):
    """A YOLO-layout ONNX model: output ``predictions`` (one image's head output) for every image of
    the batch, plus 0 x each image's mean (so the output depends on the graph's input).
    ``input_shape`` and ``output_shape`` (default: ``[1] + predictions' shape``) may name dynamic axes."""
    predictions = np.asarray(predictions, np.float32)[None]
    const = numpy_helper.from_array(predictions, "predictions")
    zero = numpy_helper.from_array(np.zeros(1, np.float32), "zero")
    last_axis = numpy_helper.from_array(np.array([3], np.int64), "last_axis")
    nodes = [helper.make_node("Cast", ["images"], ["x"], to=TensorProto.FLOAT),
             helper.make_node("ReduceMean", ["x"], ["mean"], axes=[1, 2, 3], keepdims=1),
             helper.make_node("Squeeze", ["mean", "last_axis"], ["image_mean"]),  # (batch, 1, 1)
             helper.make_node("Mul", ["image_mean", "zero"], ["nothing"]),
             helper.make_node("Add", ["predictions", "nothing"], ["output0"])]
    output_shape = list(predictions.shape) if output_shape is None else list(output_shape)
    graph = helper.make_graph(nodes, "constant_yolo", [helper.make_tensor_value_info("images", dtype, list(input_shape))],
                              [helper.make_tensor_value_info("output0", TensorProto.FLOAT, output_shape)],
                              initializer=[const, zero, last_axis])
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    helper.set_model_props(model, {"names": names})
    onnx.checker.check_model(model)
    onnx.save(model, path)
    return path
