"""Aerodynamics: the supersonic boundary-element method (``aero.bem``) and piston theory
(``aero.piston``), both behind the :class:`solver_core.aero.model.AeroModel` interface."""
