"""The outside reference data the tests compare against, shipped in the repository's ``data/``
(each folder's README says where it comes from). A missing file fails the test that needs it:
a reference check must never pass by being skipped."""
from pathlib import Path

import pytest

from solver_core.resources import share_root

DATA = share_root() / "data"
HA145_DECKS = DATA / "nastran" / "ha145_15deg_swept_wing"
HA145B_OP4 = DATA / "nastran" / "ha145b_bah_wing" / "ha145b.op4"


def require(path: Path) -> Path:
    """``path`` if it exists; otherwise fail the calling test naming where it looked."""
    if not path.exists():
        pytest.fail(f"reference data {path} not found (it ships in the repository's data/)")
    return path
