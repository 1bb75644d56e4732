"""Which table answers a precompute request: the BEM formulation is part of the identity.

A table built with the mean-plane method must not be reused for a request of the direct BEM
(the product default), nor the other way round; tables written before the formulation was
recorded were mean-plane builds unless their ``aero_options`` said "direct"."""
from __future__ import annotations

import pytest

from flutter_ros.table_build import TableRequest, _matches, table_formulation
from test_tables_qtable import make_table

MACHS, KS = [1.5, 2.5], [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0]


def request(**kw):
    return TableRequest(wing="w.yaml", machs=MACHS, ks=KS, method="bem", thickness=False,
                        n_modes=3, **kw)


@pytest.mark.parametrize("metadata, formulation", [
    ({"bem_formulation": "direct"}, "direct"),
    ({"bem_formulation": "mean-plane"}, "mean-plane"),
    ({"aero_options": {}}, "mean-plane"),                        # written before it was recorded
    ({"aero_options": {"formulation": "direct"}}, "direct"),
])
def test_formulation_of_a_bem_table(metadata, formulation):
    table = make_table(method="bem", metadata=metadata)
    assert table_formulation(table) == formulation
    assert _matches(table, request(bem_formulation=formulation), "abc123") is None
    other = "mean-plane" if formulation == "direct" else "direct"
    why = _matches(table, request(bem_formulation=other), "abc123")
    assert why == f"BEM formulation {formulation!r} != {other!r}"


def test_default_request_is_the_direct_bem():
    assert request().bem_formulation == "direct"
    assert table_formulation(make_table(method="piston")) is None
