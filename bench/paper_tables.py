"""The paper's Tables 4 and 5 end to end: prints one table beside the paper's rows.

    .venv/bin/python bench/paper_tables.py [options of `flutter-core paper-tables --help`]

The same code as ``flutter-core paper-tables`` (solver_core/cli/commands/paper_tables.py,
solver_core/validation/); discussion of the numbers: docs/PAPER_TABLES.md. Default: all
four cases, every aerodynamic variant, K and p-k, plate and Nastran-deck modes, 6 modes,
3 Mach numbers × 9 reduced frequencies per table (about 3 minutes on 2 cores).
"""
from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from solver_core.cli import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main(["paper-tables", *sys.argv[1:]]))
