"""evaluate_bag's JSON contract on a shared bag and on a bag without ground truth."""
import json

import pytest
import rosbag

from safety_pipeline.tools import evaluate_bag


def last_json(capsys):
    return json.loads(capsys.readouterr().out.strip().splitlines()[-1])


def test_evaluate_bag_reproduces_the_recorded_iou_and_replays_our_core(shared_bags, capsys):
    assert evaluate_bag.main(["--json", str(shared_bags / "Test3.bag")]) == 0
    (entry,) = last_json(capsys)
    assert entry["bag"] == "Test3.bag"
    assert set(entry) >= {"recorded", "recomputed", "ours"}
    assert entry["recorded"]["iou"] == pytest.approx(0.1213, abs=1e-4)
    assert entry["recomputed"]["iou"] == pytest.approx(entry["recorded"]["iou"], abs=1e-9)
    assert entry["recorded"]["land_points"] == 138
    assert 0.0 < entry["ours"]["valid_percentage"] <= 100.0
    assert entry["ours"]["land_points"] > 0
    assert entry["ours"]["search_ms_median"] < entry["recorded"]["search_ms_median"]


def test_a_bag_without_ground_truth_is_reported_with_nulls(shared_bags, tmp_path, capsys):
    path = tmp_path / "no_ground_truth.bag"
    with rosbag.Bag(str(shared_bags / "Test3.bag")) as source, rosbag.Bag(str(path), "w") as target:
        for topic, msg, stamp in source.read_messages(topics=["/projected_map", "/mavros/local_position/pose"]):
            target.write(topic, msg, stamp)
    evaluate_bag.main(["--json", str(path)])
    (entry,) = last_json(capsys)
    assert entry["recorded"] == {"iou": None, "valid_percentage": None, "land_points": None, "search_ms_median": None}
    assert entry["recomputed"]["iou"] is None
    assert entry["ours"]["valid_percentage"] is None and entry["ours"]["land_points"] > 0
    assert "no /Ground_Truth_Occupancy_Grid" in entry["note"]
