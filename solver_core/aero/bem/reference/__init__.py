"""Adaptive reference integrators of the BEM element integrals (eqs. 13–17): general bilinear
elements, cone-aware iterated quadrature with root substitutions and Hadamard finite parts,
and the closed-form steady doublet moments (eq. 17). Slow (10–40 ms per element) and written
independently of the assembly kernels, they are what the tests and the error study
(:mod:`solver_core.validation.error_study`, Tables 1–3) check the production kernels
against; no production module imports them (test/test_layout.py). Derivation:
docs/BEM_DERIVATION.md.
"""
