"""One module per ``flutter-core`` subcommand (see :mod:`solver_core.cli`)."""
