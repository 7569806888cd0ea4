import subprocess

from conftest import REPO


def test_catkin_lint_strict_reports_nothing():
    result = subprocess.run(["catkin_lint", "-W1", "--strict", str(REPO), str(REPO / "compat" / "mavros_msgs")],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "found 0 problems" in result.stderr + result.stdout
