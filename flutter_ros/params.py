"""Declaring and validating node parameters from one table of specifications.

Each :class:`ParamSpec` states the name, default, unit, allowed range or choices and a
one-line description; :func:`declare` declares them all on a node with descriptors that
say so (``ros2 param describe`` shows unit and range), checks the values given at start
(from a params YAML file) and installs a callback that rejects a bad runtime change with
a reason naming the parameter and the value.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Optional, Sequence

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)

__all__ = ["ParamSpec", "ParameterValueError", "declare", "check_value"]


class ParameterValueError(ValueError):
    """A parameter value is outside its range or choices; the message names both."""


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: ``default`` fixes the type (float, int, bool, str or a list of float).

    ``low``/``high`` bound numbers (inclusive) and the elements of a float list;
    ``choices`` restricts a string; ``read_only`` parameters cannot change after start.
    """

    name: str
    default: Any
    description: str
    unit: str = ""
    low: Optional[float] = None
    high: Optional[float] = None
    choices: Optional[Sequence[str]] = None
    read_only: bool = False

    def descriptor(self) -> ParameterDescriptor:
        text = self.description + (f" [{self.unit}]" if self.unit else "")
        constraints = []
        if self.low is not None or self.high is not None:
            constraints.append(f"range [{self.low}, {self.high}]")
        if self.choices:
            constraints.append("one of " + ", ".join(self.choices))
        d = ParameterDescriptor(description=text, read_only=self.read_only,
                                additional_constraints="; ".join(constraints))
        if isinstance(self.default, bool):
            return d
        if isinstance(self.default, float) and self.low is not None and self.high is not None:
            d.floating_point_range = [FloatingPointRange(from_value=float(self.low),
                                                         to_value=float(self.high), step=0.0)]
        elif isinstance(self.default, int) and self.low is not None and self.high is not None:
            d.integer_range = [IntegerRange(from_value=int(self.low), to_value=int(self.high),
                                            step=1)]
        return d


def check_value(spec: ParamSpec, value: Any) -> Any:
    """``value`` if it satisfies ``spec``, else :class:`ParameterValueError` naming both."""
    def bad(why: str) -> ParameterValueError:
        return ParameterValueError(f"parameter {spec.name} = {value!r}: {why}")

    numbers = list(value) if isinstance(spec.default, list) else [value]
    if isinstance(spec.default, (float, int)) and not isinstance(spec.default, bool) \
            or isinstance(spec.default, list):
        for v in numbers:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise bad("must be a finite number")
            if spec.low is not None and v < spec.low:
                raise bad(f"must be >= {spec.low}" + (f" {spec.unit}" if spec.unit else ""))
            if spec.high is not None and v > spec.high:
                raise bad(f"must be <= {spec.high}" + (f" {spec.unit}" if spec.unit else ""))
    if spec.choices is not None and value not in spec.choices:
        raise bad("must be one of " + ", ".join(repr(c) for c in spec.choices))
    return value


def declare(node, specs: Sequence[ParamSpec], on_change=None) -> dict[str, Any]:
    """Declare ``specs`` on ``node``; return the validated values by name.

    Raises :class:`ParameterValueError` for a bad start value. ``on_change(name, value)``
    (optional) is called for each accepted runtime change.
    """
    by_name = {s.name: s for s in specs}
    values = {}
    for spec in specs:
        value = node.declare_parameter(spec.name, spec.default, spec.descriptor()).value
        values[spec.name] = check_value(spec, list(value) if isinstance(spec.default, list)
                                        else value)

    def validate(params) -> SetParametersResult:
        for p in params:
            spec = by_name.get(p.name)
            if spec is None:
                continue
            try:
                check_value(spec, list(p.value) if isinstance(spec.default, list) else p.value)
            except ParameterValueError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
        if on_change is not None:
            for p in params:
                if p.name in by_name:
                    on_change(p.name, p.value)
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(validate)
    return values
