"""``python -m solver_core`` is the ``flutter-core`` command line."""
import sys

from solver_core.cli import main

sys.exit(main())
