"""Lazy package exports (PEP 562), in the manner of scipy's submodule loading.

A package ``__init__`` declares which module holds each public name; the module
is imported the first time the name is read, so that importing a package (or
its light ground floor, ``errors`` and ``validation``) does not pull in
python-control, cvxpy or matplotlib.
"""

from __future__ import annotations

import importlib

__all__ = ["lazy_exports"]


def lazy_exports(package: str, exports: dict[str, str]):
    """``(__getattr__, __dir__, __all__)`` for ``package`` exporting ``{name: module}``.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    exports : dict of str to str
        Each public name and the absolute name of the module defining it.

    Returns
    -------
    tuple
        The module-level ``__getattr__`` and ``__dir__`` functions (PEP 562) and the sorted ``__all__``.
    """
    def __getattr__(name: str):
        try:
            module = exports[name]
        except KeyError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        return getattr(importlib.import_module(module), name)

    def __dir__():
        return sorted(exports)

    return __getattr__, __dir__, sorted(exports)
