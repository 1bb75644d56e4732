"""Where the project's outside reference data lives: the ``shared/`` folder beside the
repository (``../shared`` of the work tree, as laid out for developers and CI), or the
folder named by ``FLUTTER_ROS_SHARED``. A missing folder fails the test that needs it:
a reference check must never pass by being skipped."""
import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("FLUTTER_ROS_SHARED", REPO.parent / "shared"))
HA145_DECKS = SHARED / "benchmarks" / "ha145_15deg_swept_wing"
HA145B_OP4 = SHARED / "benchmarks" / "ha145b_bah_wing" / "ha145b.op4"


def require(path: Path) -> Path:
    """``path`` if it exists; otherwise fail the calling test with a message saying where it looked."""
    if not path.exists():
        pytest.fail(f"reference data {path} not found (set FLUTTER_ROS_SHARED to the shared/ folder)")
    return path
