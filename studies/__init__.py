"""Studies built on hinfdesign and allocation: simulation, sweeps, campaigns, reports and the command line."""

from hinfdesign import _version

__version__ = _version.__version__
