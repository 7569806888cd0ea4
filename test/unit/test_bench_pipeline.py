"""bench_pipeline on a few frames, end to end (its own roscore and safety_pipeline.launch): every
/occupancy_output is traced to a played frame, outputs come, the latency is finite and positive.
Behaviour only; the figures of speed depend on the host."""
import json
import math
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
FRAMES = 40


def test_every_output_is_traced_to_a_frame_stamp_with_a_finite_positive_latency():
    result = subprocess.run([sys.executable, str(REPO / "scripts" / "bench_pipeline"), "--frames", str(FRAMES),
                             "--json"], capture_output=True, text=True, timeout=150)
    assert result.returncode == 0, result.stdout + result.stderr
    figures = json.loads(result.stdout.strip().splitlines()[-1])
    assert figures["frames"] == FRAMES
    assert 0 < figures["outputs"] <= figures["maps"] <= figures["clouds"] <= FRAMES
    assert figures["maps_untraced"] == 0 and figures["outputs_untraced"] == 0, "a map or grid of no played frame"
    for name in ("latency_ms_min", "latency_ms_median", "latency_ms_p95", "latency_ms_max"):
        assert math.isfinite(figures[name]) and figures[name] > 0.0, name
    assert figures["latency_ms_min"] <= figures["latency_ms_median"] <= figures["latency_ms_max"]
    assert figures["output_share"] == figures["outputs"] / FRAMES
    assert "latency image stamp -> /occupancy_output" in result.stdout
