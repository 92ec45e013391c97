"""The versions of Python and of the packages that produced a result, for result files and reports."""

from __future__ import annotations

import platform
from importlib import metadata

__all__ = ["PACKAGES", "package_versions"]

#: The packages whose versions a result records.
PACKAGES = ("jointdesign", "numpy", "scipy", "control", "cvxpy", "clarabel", "matplotlib", "daqp")


def package_versions(names=PACKAGES) -> dict[str, str]:
    """``{"python": ..., name: version or "not installed"}``."""
    out = {"python": platform.python_version()}
    for name in names:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out
