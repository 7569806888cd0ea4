from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SHARED_DATA = REPO.parent / "shared" / "data"


@pytest.fixture
def shared_bags():
    """The authors' bags beside the checkout (../shared/data/bags); CI has the same folder."""
    folder = SHARED_DATA / "bags"
    if not folder.is_dir():
        pytest.fail(f"shared data not found at {folder}: the tests read the authors' bags from there")
    return folder
