"""Structure–aerodynamics coupling: mode shapes at the aerodynamic force points, the
generalized aerodynamic forces Q_hh(M, k), and the Q table built from them.

    modes = modes_at_points(modal_model, aero_model.points)          # eqs. 29, 31–32
    Q = generalized_forces(aero_model, modes, mach, k, b_ref)          # Q_hh = Wᵀ F / q
    table = build_qtable(wing, modal_model, machs, ks, method="bem")   # -> tables.QTable
"""
from solver_core.coupling.generalized_forces import generalized_forces
from solver_core.coupling.shape_transfer import (CouplingInputError, ModesAtPoints,
                                                 downwash_over_speed, merge_coincident_nodes,
                                                 modes_at_points)
from solver_core.coupling.spline import SplineInputError, SurfaceSpline, infinite_plate_spline
from solver_core.coupling.table_builder import build_qtable, make_aero_model, piston_modal_Q0_Q1

__all__ = ["generalized_forces", "modes_at_points", "ModesAtPoints", "downwash_over_speed",
           "merge_coincident_nodes", "infinite_plate_spline", "SurfaceSpline", "build_qtable",
           "make_aero_model", "piston_modal_Q0_Q1", "CouplingInputError", "SplineInputError"]
