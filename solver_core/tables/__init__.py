"""Q(Mach, k) tables: the file format, interpolation inside them, Nastran OUTPUT4 import.

See docs/QTABLE_FORMAT.md for the on-disk layout and docs/NOTATION.md for conventions.
"""
from solver_core.tables.interpolate import MachSlice, OutOfTableError, QTableInterpolator
from solver_core.tables.nastran_op4 import import_op4
from solver_core.tables.qtable import AERO_METHODS, FORMAT_VERSION, QTable, TableError
from solver_core.tables.qtable_io import load_table, save_table

__all__ = ["QTable", "TableError", "FORMAT_VERSION", "AERO_METHODS", "save_table", "load_table",
           "QTableInterpolator", "OutOfTableError", "MachSlice", "import_op4"]
