"""Strict JSON for the command line and result files.

``json.dumps`` writes ``Infinity`` and ``NaN``, which are not JSON. Here an
infinite value becomes the string ``"inf"`` or ``"-inf"``, NaN becomes ``null``,
numpy scalars and arrays become numbers and lists, and dataclasses become
objects, so every output parses with a strict JSON reader.
"""

from __future__ import annotations

import dataclasses
import json
import math
from typing import Any

import numpy as np

__all__ = ["to_jsonable", "dumps"]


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
