"""Supersonic boundary-element method (the paper's section 3)."""
