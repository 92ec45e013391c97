"""The magnitudes a number given by a user may have: zero, or an absolute value in [MIN_MAGNITUDE, MAX_MAGNITUDE].

No physical quantity of this toolkit needs more, and the products and squares of numbers beyond these bounds
underflow or overflow a double (1e150 squared is 1e300, near the largest double 1.8e308), which is what turns into
NaN, inf or a hung solver. The command line (``studies.cli.arguments``) and study files (``studies.study.config``)
refuse such numbers with the same bounds. No numerical library is imported here, so the command line can check its
arguments before loading one.
"""

__all__ = ["MIN_MAGNITUDE", "MAX_MAGNITUDE"]

MIN_MAGNITUDE = 1e-150
MAX_MAGNITUDE = 1e150
