"""Independent reference solutions for the aerodynamic tests.

Nothing here imports ``solver_core``: these modules evaluate classical linear
supersonic theory (closed forms and accurate quadrature of exact integrals) so
that the BEM tests compare against values computed outside the code under test.
Each module states its source and the accuracy reached; each is checked by
``test/test_references.py`` against closed forms and limits.

Import from a test as ``from reference.thickness_wave_drag import ...`` (pytest
puts ``test/`` on ``sys.path``; the name ``test`` itself is taken by the
standard library).
"""
