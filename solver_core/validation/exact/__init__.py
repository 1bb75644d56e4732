"""Independent reference solutions: the exact and closed-form results the tests, the benchmarks
and the validation runs compare the BEM, the piston theory and the flutter solvers against.

These modules evaluate classical linear supersonic theory (closed forms and accurate
quadrature of exact integrals) and classical panel-flutter closed forms; none of them calls
the aerodynamic or flutter code under test (``dowell_panel`` only packs its closed-form Q into
a :class:`solver_core.tables.QTable`). Each module states its source and the accuracy reached;
each is checked by ``test/test_references.py`` against closed forms and limits.
"""
