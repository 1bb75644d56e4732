"""End-to-end validation cases: the paper's Tables 4 and 5 (docs/PAPER_TABLES.md)."""
from solver_core.validation.paper_cases import (PAPER_CASES, VARIANTS, AeroVariant, PaperCase,
                                                PaperTablesInputError)
from solver_core.validation.paper_report import (format_paper_table, format_si_table,
                                                 thickness_effects)
from solver_core.validation.paper_run import CaseResult, run_paper_tables

__all__ = ["PAPER_CASES", "VARIANTS", "AeroVariant", "CaseResult", "PaperCase",
           "PaperTablesInputError", "run_paper_tables", "format_paper_table", "format_si_table",
           "thickness_effects"]
