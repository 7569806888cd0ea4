"""Each node's parameters are declared once: config/NODE.yaml and the tables of docs/nodes/ are
what scripts/param_tables writes from the declarations, and read_params keeps get_param's types,
ranges, errors, aliases and the ranges that depend on earlier parameters."""
import pytest
import rospy

from safety_pipeline.nodes import params
from safety_pipeline.nodes.params import Alias, Depends, Param, ParameterError, read_params
from safety_pipeline.tools import param_tables


def test_config_and_docs_are_what_the_declarations_give(capsys):
    assert param_tables.main(["--check"]) == 0, capsys.readouterr().out


def test_every_node_with_a_page_has_a_declaration_and_a_config():
    pages = {path.stem for path in (param_tables.REPO / "docs" / "nodes").glob("*.md")}
    nodes = set(param_tables.PYTHON_NODES + param_tables.CPP_NODES)
    assert nodes == pages
    assert all((param_tables.REPO / "config" / f"{node}.yaml").is_file() for node in nodes)


@pytest.fixture
def server(monkeypatch):
    """A private parameter server without a master: name (without ~) -> value."""
    values = {}
    monkeypatch.setattr(rospy, "get_param", lambda name, default=None: values.get(name.lstrip("~"), default))
    monkeypatch.setattr(rospy, "has_param", lambda name: name.lstrip("~") in values)
    monkeypatch.setattr(params, "_read", set())
    return values


DECLARATIONS = (
    Param("rate", 10.0, float, "Hz", lambda v: v > 0, "> 0"),
    Param("burst", 15.0, float, "Hz", Depends(lambda v, p: v >= p.rate), ">= ~rate"),
    Param("frame", "map", str, "frame", aliases=(Alias("old_frame"),)),
)


def test_read_params_gives_the_defaults_and_records_every_name(server):
    values = read_params(DECLARATIONS)
    assert (values.rate, values.burst, values.frame) == (10.0, 15.0, "map")
    assert params._read == {"rate", "burst", "frame", "old_frame"}


def test_read_params_converts_ints_to_floats_and_reads_aliases(server):
    server.update(rate=20, old_frame="odom")
    values = read_params(DECLARATIONS[:1] + DECLARATIONS[2:])
    assert values.rate == 20.0 and isinstance(values.rate, float) and values.frame == "odom"


def test_an_older_name_set_over_the_config_wins_over_the_current_one(server):
    server.update(frame="map", old_frame="odom")   # the config YAML sets every current name
    assert read_params(DECLARATIONS[2:]).frame == "odom"


@pytest.mark.parametrize("setting, message", [
    ({"rate": "fast"}, "parameter ~rate must be of type float, got 'fast' (str)"),
    ({"rate": True}, "parameter ~rate must be of type float, got True (bool)"),
    ({"rate": -1.0}, "parameter ~rate = -1.0 is out of range: must be > 0"),
    ({"burst": 5.0}, "parameter ~burst = 5.0 is out of range: must be >= ~rate"),
    ({"old_frame": 3}, "parameter ~old_frame must be of type str, got 3 (int)"),
])
def test_read_params_refuses_a_bad_value_naming_it(server, setting, message):
    server.update(setting)
    with pytest.raises(ParameterError) as raised:
        read_params(DECLARATIONS)
    assert str(raised.value) == message


@pytest.mark.parametrize("value, message", [
    ("tensorrt", "parameter ~runtime = 'tensorrt' is out of range: must be one of auto, torch, onnxruntime"),
    ("", "parameter ~runtime = '' is out of range: must be one of auto, torch, onnxruntime"),
    (1, "parameter ~runtime must be of type str, got 1 (int)"),
])
def test_the_point_cloud_generators_runtime_is_one_of_the_builtins_runtimes(server, value, message):
    from safety_pipeline.nodes.point_cloud_generator import PARAMS
    assert read_params(PARAMS).runtime == "auto"
    server["runtime"] = value
    with pytest.raises(ParameterError) as raised:
        read_params(PARAMS)
    assert (str(raised.value), raised.value.name) == (message, "runtime")


def test_read_params_defaults_replace_the_declared_ones_but_a_set_value_wins(server):
    assert read_params(DECLARATIONS[:1], defaults={"rate": 30.0}).rate == 30.0
    server["rate"] = 40.0
    assert read_params(DECLARATIONS[:1], defaults={"rate": 30.0}).rate == 40.0


@pytest.mark.parametrize("node, name, older", [
    ("landing_commander", "safety_radius", "safety_dist"),
    ("mission_driver", "arrival_tolerance", "tolerance"),
    ("mission_driver", "setpoint_rate", "rate"),
    ("sim_world", "frame_id", "map_frame"),
    ("temporal_octomap", "sensor_model/max_range", "max_range"),
    ("temporal_octomap", "occupancy_min_z", "min_z"),
    ("temporal_octomap", "occupancy_max_z", "max_z"),
])
def test_a_parameter_named_as_in_the_other_nodes_still_reads_its_older_name(node, name, older):
    rows = {row["name"]: row for row in param_tables.rows_of(node)}
    assert rows[name]["aliases"] == [older]
    assert older not in rows
