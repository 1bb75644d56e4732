"""Declaring and validating node parameters from one table of specifications.

Each :class:`ParamSpec` states the name, default, unit, allowed range or choices, what a
string means (a topic name, a file to read, a file to write) and a one-line description;
:func:`declare` declares them all on a node with descriptors that say so (``ros2 param
describe`` shows unit and range), checks the values given at start (from a params YAML file)
and installs a callback that rejects a bad runtime change with a reason naming the parameter
and the value. :func:`init_rclpy` and :func:`config_errors` give a node's entry point the start-up
contract: a bad parameter, a params file that cannot be read or parsed → one line on stderr
naming it, exit status 2, no traceback.
"""
from __future__ import annotations

import math
import os
import re
import stat
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional, Sequence

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)

__all__ = ["ParamSpec", "ParameterValueError", "declare", "check_value", "config_errors",
           "init_rclpy", "run_node", "one_line", "TOPIC", "FILE", "OUTPUT", "TEXT", "HASH", "HASHES"]

#: ``ParamSpec.kind`` of a string that names a ROS 2 topic (relative, private ``~/`` and
#: ``{node}`` substitutions allowed; checked with rclpy's validators after expansion).
TOPIC = "topic"
#: ``ParamSpec.kind`` of a path to a file that is read: it must exist at start-up.
FILE = "file"
#: ``ParamSpec.kind`` of the path of a table file to write (:func:`table_build.check_output`).
OUTPUT = "output"
#: ``ParamSpec.kind`` of a free text that goes into messages (one line, no NUL).
TEXT = "text"
#: ``ParamSpec.kind`` of a sha256 content hash (64 lowercase hex digits), or empty (none).
HASH = "hash"
#: ``ParamSpec.kind`` of a list of sha256 content hashes (``default`` an empty list: the
#: parameter is declared as a string array without a value, and reads as the empty list).
HASHES = "hashes"
_KINDS = ("", TOPIC, FILE, OUTPUT, TEXT, HASH, HASHES)
_HEX = frozenset("0123456789abcdef")


def _hash_problem(value) -> Optional[str]:
    if not isinstance(value, str):
        return "must be a string"
    if len(value) != 64 or not _HEX.issuperset(value):
        return "not a sha256 content hash (64 lowercase hex digits)"
    return None


class ParameterValueError(ValueError):
    """A parameter value is outside its range or choices; the message names both."""


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: ``default`` fixes the type (float, int, bool, str or a list of float).

    ``low``/``high`` bound numbers (inclusive) and the elements of a float list;
    ``choices`` restricts a string; ``read_only`` parameters cannot change after start.
    ``kind`` says what a string is: :data:`TOPIC`, :data:`FILE` (``optional``: empty means
    none; ``resolve`` maps the value to the path looked at and ``lookup`` says, for the
    message, where it looks up a relative path — default: the working directory) or
    :data:`OUTPUT`.
    """

    name: str
    default: Any
    description: str
    unit: str = ""
    low: Optional[float] = None
    high: Optional[float] = None
    choices: Optional[Sequence[str]] = None
    read_only: bool = False
    kind: str = ""
    optional: bool = False
    resolve: Optional[Callable[[str], os.PathLike]] = None
    lookup: str = ""

    def __post_init__(self):
        if self.kind not in _KINDS:
            raise ValueError(f"ParamSpec {self.name}: kind = {self.kind!r}: must be one of "
                             + ", ".join(repr(k) for k in _KINDS))
        if self.kind == HASHES:
            if self.default != []:
                raise ValueError(f"ParamSpec {self.name}: kind {self.kind!r} needs the default []")
        elif self.kind and not isinstance(self.default, str):
            raise ValueError(f"ParamSpec {self.name}: kind {self.kind!r} needs a str default")

    def descriptor(self) -> ParameterDescriptor:
        text = self.description + (f" [{self.unit}]" if self.unit else "")
        constraints = []
        if self.low is not None or self.high is not None:
            constraints.append(f"range [{self.low}, {self.high}]")
        if self.choices:
            constraints.append("one of " + ", ".join(self.choices))
        if self.kind == TOPIC:
            constraints.append("a valid ROS 2 topic name")
        elif self.kind == FILE:
            constraints.append("an existing readable file" + (" or empty" if self.optional else ""))
        elif self.kind == OUTPUT:
            constraints.append("a file name in an existing directory, or under the working "
                               "directory")
        elif self.kind == HASH:
            constraints.append("a sha256 content hash (64 lowercase hex digits), or empty")
        elif self.kind == HASHES:
            constraints.append("a list of sha256 content hashes; not given: any")
        elif self.kind == TEXT:
            constraints.append("one line of text")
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


def one_line(exc: BaseException) -> str:
    """The first line of ``exc``'s message, without rcl's trailing source location(s)."""
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return re.sub(r"(, at \S+:\d+)+$", "", text).rstrip(":")


def _topic_problem(value: str, node_name: str, namespace: str) -> Optional[str]:
    """Why ``value`` is not a usable topic name for node ``node_name`` in ``namespace``
    (rclpy's own validators, before and after expansion), or None."""
    from rclpy.exceptions import NameValidationException
    from rclpy.expand_topic_name import expand_topic_name
    from rclpy.validate_full_topic_name import validate_full_topic_name
    from rclpy.validate_topic_name import validate_topic_name

    try:
        validate_topic_name(value)
        validate_full_topic_name(expand_topic_name(value, node_name, namespace))
    except (NameValidationException, ValueError) as exc:
        return "not a valid ROS 2 topic name: " + one_line(exc).removeprefix(
            "Invalid topic name: ")
    return None


def _file_problem(spec: ParamSpec, value: str) -> Optional[str]:
    """Why the file ``value`` cannot be read (checked now, on the file system), or None."""
    path = Path(value)
    try:
        path = Path(spec.resolve(value)) if spec.resolve is not None else path
        st = os.stat(path)
    except FileNotFoundError:
        if Path(value).is_absolute():
            return "file not found"
        if spec.lookup:
            return (f"file not found (a relative path is looked up in {spec.lookup}; "
                    f"working directory {os.getcwd()})")
        return f"file not found (relative to the working directory {os.getcwd()})"
    except OSError as exc:
        return f"cannot be used: {exc.strerror or exc}"
    if stat.S_ISDIR(st.st_mode):
        return f"{path} is a directory, not a file"
    if not stat.S_ISREG(st.st_mode):
        return f"{path} is not a regular file"
    if not os.access(path, os.R_OK):
        return f"{path} is not readable (permission denied)"
    return None


def check_value(spec: ParamSpec, value: Any, *, node_name: str = "node", namespace: str = "/",
                at_start: bool = True) -> Any:
    """``value`` if it satisfies ``spec``, else :class:`ParameterValueError` naming both.

    Topic names are expanded for node ``node_name`` in ``namespace`` (``{node}``, ``~``)
    before the full-name check. With ``at_start`` (the values a node starts with) the file
    system is consulted too: a :data:`FILE` must exist and be readable, an :data:`OUTPUT`
    must lie in an allowed place. A runtime change (``at_start=False``) is checked for type
    and form only; a runtime ``table_path`` that cannot be loaded is refused by the load,
    which says why on /diagnostics.
    """
    def bad(why: str) -> ParameterValueError:
        return ParameterValueError(f"parameter {spec.name} = {value!r}: {why}")

    if spec.kind == HASHES:
        if not isinstance(value, (list, tuple)):
            raise bad("must be a list of strings")
        for v in value:
            problem = _hash_problem(v)
            if problem:
                raise bad(f"element {v!r}: {problem}")
        return value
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
    if isinstance(spec.default, str):
        if not isinstance(value, str):
            raise bad("must be a string")
        if "\x00" in value:
            # rcl's C functions and the OS would silently cut the string there
            raise bad("must not contain a NUL character")
    if spec.choices is not None and value not in spec.choices:
        raise bad("must be one of " + ", ".join(repr(c) for c in spec.choices))
    if spec.kind == TOPIC:
        problem = _topic_problem(value, node_name, namespace)
        if problem:
            raise bad(problem)
    elif spec.kind == HASH:
        problem = _hash_problem(value) if value else None
        if problem:
            raise bad(problem)
    elif spec.kind == TEXT:
        if "\n" in value or "\r" in value:
            raise bad("must be one line")
    elif spec.kind in (FILE, OUTPUT) and value == "":
        if not spec.optional:
            raise bad("must not be empty")
    elif spec.kind == FILE and at_start:
        problem = _file_problem(spec, value)
        if problem:
            raise bad(problem)
    elif spec.kind == OUTPUT and at_start:
        from flutter_ros.table_build import OutputPathError, check_output

        try:
            check_output(value)
        except OutputPathError as exc:
            raise bad(exc.reason) from None
    return value


def declare(node, specs: Sequence[ParamSpec], on_change=None) -> dict[str, Any]:
    """Declare ``specs`` on ``node``; return the validated values by name.

    Raises :class:`ParameterValueError` for a bad start value. ``on_change(changes)``
    (optional) is called with the runtime changes of one call that passed the checks ({name:
    value}, all at once: e.g. speed_min and speed_max together); when it returns a string,
    the change is refused with that reason (SetParameters unsuccessful), e.g. a
    ``table_path`` whose table does not load — so a parameter names what is in use.
    A :data:`HASHES` parameter given no value reads as the empty list.
    """
    from rclpy.parameter import Parameter

    by_name = {s.name: s for s in specs}
    where = {"node_name": node.get_name(), "namespace": node.get_namespace()}
    values = {}
    for spec in specs:
        if spec.kind == HASHES:
            # an empty list has no type rclpy can infer: declared typed, without a value
            value = node.declare_parameter(spec.name, Parameter.Type.STRING_ARRAY,
                                           spec.descriptor()).value
            value = [] if value is None else value
        else:
            value = node.declare_parameter(spec.name, spec.default, spec.descriptor()).value
        values[spec.name] = check_value(spec, list(value) if isinstance(spec.default, list)
                                        else value, **where)

    def validate(params) -> SetParametersResult:
        for p in params:
            spec = by_name.get(p.name)
            if spec is None:
                continue
            try:
                given = [] if p.value is None and spec.kind == HASHES else p.value
                check_value(spec, list(given) if isinstance(spec.default, list) else given,
                            at_start=False, **where)
            except ParameterValueError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
        if on_change is not None:
            changes = {p.name: [] if p.value is None and by_name[p.name].kind == HASHES
                       else p.value for p in params if p.name in by_name}
            refused = on_change(changes) if changes else None
            if refused:
                return SetParametersResult(successful=False, reason=str(refused))
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(validate)
    return values


def config_errors() -> tuple:
    """The exception types that mean a bad parameter (value or type) at start-up: a node's
    main turns them into one line (:func:`one_line`) and exit status 2."""
    from rclpy.exceptions import InvalidParameterTypeException, ParameterException

    return (ParameterValueError, InvalidParameterTypeException, ParameterException)


def init_rclpy(program: str, args) -> bool:
    """``rclpy.init(args=args)``; False after printing ``<program>: error: <one line>`` when
    rcl refuses the arguments (a params file missing or not parseable, a bad ``-p`` rule).

    rcl also logs its own ``Failed to parse global arguments`` line on stderr; that is held
    back while rcl initialises and dropped on failure (the one line says the same and more),
    shown on success."""
    import tempfile

    import rclpy
    from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

    failure = None
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as held:
        os.dup2(held.fileno(), 2)
        try:
            rclpy.init(args=args)
        except _rclpy.RCLError as exc:
            failure = exc
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        if failure is None:
            held.seek(0)
            said = held.read()
            if said:
                sys.stderr.flush()
                os.write(2, said)
    if failure is not None:
        print(f"{program}: error: {one_line(failure)}", file=sys.stderr)
        return False
    return True


def run_node(program: str, args, make_node: Callable[[], Any], spin: Callable[[Any], None],
             errors: tuple = ()) -> int:
    """A node's entry point: rclpy initialised from ``args`` (default sys.argv), the node
    made and spun until Ctrl-C or shutdown, then destroyed. A bad parameter
    (:func:`config_errors`, plus ``errors``) is one line ``<program>: error: …`` on stderr
    and exit status 2."""
    import rclpy
    from rclpy.executors import ExternalShutdownException

    if not init_rclpy(program, args if args is not None else sys.argv):
        return 2
    node = None
    try:
        node = make_node()
        spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except config_errors() + tuple(errors) as exc:
        print(f"{program}: error: {one_line(exc)}", file=sys.stderr)
        return 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
