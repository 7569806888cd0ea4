import subprocess

from conftest import REPO


def test_catkin_lint_strict_reports_nothing():
    compat = sorted(str(path) for path in (REPO / "compat").iterdir() if path.is_dir())
    result = subprocess.run(["catkin_lint", "-W1", "--strict", str(REPO), *compat], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "found 0 problems" in result.stderr + result.stdout
