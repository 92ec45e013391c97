"""Strict JSON for the command line and result files, written and read.

``json.dumps`` writes ``Infinity`` and ``NaN``, which are not JSON. Here an
infinite value becomes the string ``"inf"`` or ``"-inf"``, NaN becomes ``null``,
numpy scalars and arrays become numbers and lists, and dataclasses become
objects, so every output parses with a strict JSON reader. :func:`loads_strict`
reads a user-given file as strict JSON (RFC 8259): ``NaN`` and ``Infinity``,
a key given twice and nesting deeper than :data:`MAX_DEPTH` are refused with
one :class:`~hinfdesign.errors.InvalidArgumentError`.
"""

from __future__ import annotations

import collections
import dataclasses
import json
import math
from typing import Any

import numpy as np

from hinfdesign.errors import InvalidArgumentError

__all__ = ["MAX_DEPTH", "to_jsonable", "dumps", "loads_strict"]

#: Deepest nesting of arrays and objects :func:`loads_strict` accepts; the files the toolkit writes nest 4 deep.
MAX_DEPTH = 32


def to_jsonable(obj: Any) -> Any:
    """Convert ``obj`` to plain JSON types (dict, list, str, int, float, bool, None).

    Parameters
    ----------
    obj : object
        Dataclasses (through ``to_dict`` when they have one), numpy arrays and scalars, complex numbers,
        tuples, dicts and paths.

    Returns
    -------
    object
        The same data in plain JSON types.
    """
    if isinstance(obj, bool) or obj is None or isinstance(obj, str):
        return obj
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        value = float(obj)
        if math.isnan(value):
            return None
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return value
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, complex):
        return {"re": to_jsonable(obj.real), "im": to_jsonable(obj.imag)}
    if isinstance(obj, np.ndarray):
        if np.iscomplexobj(obj):
            return [to_jsonable(complex(v)) for v in obj.ravel()] if obj.ndim == 1 else [to_jsonable(v) for v in obj]
        return [to_jsonable(v) for v in obj.tolist()] if obj.ndim else to_jsonable(obj.item())
    if hasattr(obj, "to_dict"):
        return to_jsonable(obj.to_dict())
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    raise TypeError(f"cannot convert {type(obj).__name__} to JSON")


def dumps(obj: Any, *, indent: int | None = 2) -> str:
    """Serialise ``obj`` as strict JSON (``allow_nan=False``).

    Parameters
    ----------
    obj : object
        Anything :func:`to_jsonable` accepts.
    indent : int or None, optional
        As :func:`json.dumps`.

    Returns
    -------
    str
    """
    return json.dumps(to_jsonable(obj), indent=indent, allow_nan=False, sort_keys=False)


class _Refused(ValueError):
    """A construct strict JSON does not allow, found while parsing."""


def _refuse_constant(name: str):
    raise _Refused(name)


class _Constant:
    """Where ``NaN`` or ``Infinity`` stood, in the second parse that finds its key."""


def _constant_key(text: str) -> str:
    """The key path ("controller.A[0][1]") of the first ``NaN``/``Infinity`` in ``text``."""
    obj = json.loads(text, parse_constant=lambda _: _Constant())
    queue = collections.deque([(obj, "")])
    while queue:
        item, where = queue.popleft()
        if isinstance(item, _Constant):
            return where or "the top level"
        if isinstance(item, dict):
            queue.extend((v, f"{where}.{k}" if where else str(k)) for k, v in item.items())
        elif isinstance(item, list):
            queue.extend((v, f"{where}[{i}]") for i, v in enumerate(item))
    return "the top level"


def _unique_keys(pairs: list) -> dict:
    out = {}
    for key, value in pairs:
        if key in out:
            raise _Refused(f"strict JSON with distinct keys (the key {key!r} appears twice in one object)")
        out[key] = value
    return out


def _depth(obj: Any) -> int:
    """The nesting depth of arrays and objects in ``obj`` (iterative: no recursion on a deep input)."""
    deepest, stack = 0, [(obj, 1)]
    while stack:
        item, level = stack.pop()
        children = item.values() if isinstance(item, dict) else item if isinstance(item, list) else None
        if children is None:
            continue
        deepest = max(deepest, level)
        if deepest > MAX_DEPTH:
            return deepest
        stack.extend((child, level + 1) for child in children)
    return deepest


def loads_strict(text: str, *, name: str, value: object) -> Any:
    """Parse ``text`` as strict JSON (module docstring).

    Parameters
    ----------
    text : str
    name, value : str, object
        The argument the text came from and its value (a path), for the message.

    Raises
    ------
    InvalidArgumentError
        For malformed JSON (with its line and column), ``NaN``/``Infinity``, a repeated key, or nesting deeper
        than :data:`MAX_DEPTH`.
    """
    try:
        obj = json.loads(text, parse_constant=_refuse_constant, object_pairs_hook=_unique_keys)
    except _Refused as exc:
        if str(exc) in ("NaN", "Infinity", "-Infinity"):
            raise InvalidArgumentError(name, value, f"strict JSON, without {exc} (at the key {_constant_key(text)!r}; "
                                                    f"write a finite number)") from None
        raise InvalidArgumentError(name, value, str(exc)) from None
    except json.JSONDecodeError as exc:
        raise InvalidArgumentError(name, value, f"JSON ({exc.msg} at line {exc.lineno} column {exc.colno})") \
            from None
    except RecursionError:
        raise InvalidArgumentError(name, value, f"JSON nested at most {MAX_DEPTH} deep") from None
    if _depth(obj) > MAX_DEPTH:
        raise InvalidArgumentError(name, value, f"JSON nested at most {MAX_DEPTH} deep")
    return obj
