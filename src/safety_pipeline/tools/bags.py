"""Reading the authors' bags (../shared/data/bags) for the landing tools."""
from pathlib import Path

import numpy as np
import rosbag

from safety_pipeline import conversions

SHARED_BAGS = Path(__file__).resolve().parents[3].parent / "shared" / "data" / "bags"


def shared_bags():
    """The shared bags beside the checkout, sorted; [] when the folder is missing."""
    return sorted(SHARED_BAGS.glob("*.bag")) if SHARED_BAGS.is_dir() else []


def read_topics(path, topics):
    """{topic: [(bag time s, msg), ...]} for the given topics of one bag (read in place)."""
    out = {topic: [] for topic in topics}
    with rosbag.Bag(str(path)) as bag:
        for topic, msg, stamp in bag.read_messages(topics=list(topics)):
            out[topic].append((stamp.to_sec(), msg))
    return out


def grid(msg):
    """(int8 array, GridMeta) of a bag's OccupancyGrid."""
    return conversions.grid_to_array(msg)


def latest_before(series, when):
    """The message of ``series`` [(t, msg)] with the latest t <= when (or the first one)."""
    times = np.array([t for t, _ in series])
    i = max(0, int(np.searchsorted(times, when, side="right")) - 1)
    return series[i][1]
