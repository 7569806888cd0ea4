"""What the launch files bring up, read by roslaunch itself (--nodes, --dump-params; no master):
safety_pipeline.launch is the flight pipeline and nothing of the simulator, writes no
/use_sim_time unless asked; every launch with the commander runs prediction by default; sim.launch
passes its vehicle args through."""
import subprocess

import pytest
import yaml

PIPELINE = {"/pose_tf", "/camera_mount_tf", "/camera_optical_tf", "/point_cloud_generator", "/temporal_octomap",
            "/people_tracker", "/landing_commander"}


def roslaunch(option, launch, *args):
    result = subprocess.run(["roslaunch", option, "safety_pipeline", launch, *args], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout


def nodes(launch, *args):
    return set(roslaunch("--nodes", launch, *args).split())


def params(launch, *args):
    return yaml.safe_load(roslaunch("--dump-params", launch, *args))


@pytest.mark.parametrize("args, expected", [
    ((), PIPELINE),
    (("vehicle:=bridge",), PIPELINE | {"/mavros"}),
    (("evaluate:=true",), PIPELINE | {"/evaluator"}),
    (("method:=paper",), PIPELINE - {"/people_tracker"}),
    (("pose_tf:=false", "publish_camera_tf:=false"), PIPELINE - {"/pose_tf", "/camera_mount_tf", "/camera_optical_tf"}),
])
def test_safety_pipeline_launch_brings_up_the_pipeline_only(args, expected):
    assert nodes("safety_pipeline.launch", *args) == expected


def test_safety_pipeline_launch_defaults_are_the_safe_method_on_the_wall_clock():
    dumped = params("safety_pipeline.launch")
    assert "/use_sim_time" not in dumped
    assert dumped["/landing_commander/predict"] is True
    assert dumped["/pose_tf/publish"] == "auto"
    assert params("safety_pipeline.launch", "use_sim_time:=true")["/use_sim_time"] is True
    assert params("safety_pipeline.launch", "method:=paper")["/landing_commander/predict"] is False


def test_safety_pipeline_launch_names_its_tunables_by_node():
    dumped = params("safety_pipeline.launch", "detector_max_range:=25", "octomap_max_range:=12")
    assert dumped["/point_cloud_generator/max_range"] == 25
    assert dumped["/temporal_octomap/sensor_model/max_range"] == 12


def test_bridge_launch_takes_the_fcu_url():
    dumped = params("safety_pipeline.launch", "vehicle:=bridge", "fcu_url:=serial:///dev/ttyACM0:921600")
    assert dumped["/mavros/fcu_url"] == "serial:///dev/ttyACM0:921600"


def test_sim_launch_passes_the_vehicle_args_through():
    args = ("world:=false", "mission:=false", "pipeline:=true", "bridge:=false", "emulator:=false")
    assert nodes("sim.launch", *args) == {"/point_cloud_generator", "/temporal_octomap", "/people_tracker",
                                         "/landing_commander"}
    assert "/use_sim_time" not in params("sim.launch", *args)
    assert params("sim.launch")["/use_sim_time"] is True


def test_rviz_launch_adds_rviz_and_takes_the_pipeline_args():
    assert nodes("safety_pipeline_rviz.launch", "method:=paper") == PIPELINE - {"/people_tracker"} | {"/rviz"}
    assert params("safety_pipeline_rviz.launch", "safety_dist:=3")["/landing_commander/safety_radius"] == 3


@pytest.mark.parametrize("launch, args", [
    ("safety_pipeline.launch", ()), ("safety_pipeline_rviz.launch", ("rviz:=false",)), ("sim.launch", ("pipeline:=true",)),
    ("mission.launch", ()),
])
def test_every_launch_with_the_commander_runs_prediction_by_default(launch, args):
    assert "/people_tracker" in nodes(launch, *args)
    dumped = params(launch, *args)
    assert dumped["/landing_commander/predict"] is True
    assert dumped["/landing_commander/selection"] == "score"


@pytest.mark.parametrize("args, selection", [
    (("method:=paper",), "nearest"), (("method:=paper", "selection:=score"), "score"),
    (("selection:=nearest",), "nearest"),
])
def test_the_paper_method_selects_the_nearest_cell_and_an_explicit_selection_wins(args, selection):
    assert params("safety_pipeline.launch", *args)["/landing_commander/selection"] == selection


@pytest.mark.parametrize("predict", [False, True])
def test_mission_launch_predict_starts_the_tracker_and_tells_the_commander(predict):
    arg = f"predict:={str(predict).lower()}"
    assert ("/people_tracker" in nodes("mission.launch", arg)) == predict
    assert params("mission.launch", arg)["/landing_commander/predict"] is predict
    assert params("mission.launch", arg)["/landing_commander/selection"] == ("score" if predict else "nearest")
