"""Readable text output of the command line: numbers, poles, transfer functions, aligned tables.

Every command's text form (without ``--json``) is built from these helpers, so
the whole command line shares one look: numbers at four significant digits,
infinities as ``inf``, repeated poles as ``-15 (x3)``, complex pairs as
``-1.2 +- 3.4j``, tables with right-aligned numeric columns, and no line wider
than :data:`MAX_WIDTH` (long series are summarised; ``--out`` writes them).
They take the JSON payload (after :func:`studies.jsonio.to_jsonable`, where
infinity is ``"inf"`` and a complex number ``{"re": .., "im": ..}``) or plain
Python and numpy values.
"""

from __future__ import annotations

import math
import re
import textwrap
from collections.abc import Iterable, Mapping, Sequence

__all__ = ["warn_if_other_plant", "MAX_WIDTH", "number", "value", "poles", "polynomial", "transfer_function", "intervals", "table",
           "fields", "render", "clip", "loop_rows", "note_kind", "note_lines"]

#: The widest line any command prints.
MAX_WIDTH = 160

# Poles closer than this (relative to their magnitude) are one repeated pole: a triple pole computed in floating
# point spreads by about eps^(1/3) ~ 6e-6 relative, well inside it.
_POLE_RTOL = 1e-3

# Longest list printed in full; longer series are summarised by their length and range.
_LIST_ITEMS = 8


def _as_float(x) -> float | None:
    if isinstance(x, str) and x in ("inf", "-inf"):
        return float(x)
    if isinstance(x, bool) or x is None:
        return None
    try:
        return float(x)
    except (TypeError, ValueError):
        return None


def number(x, digits: int = 4, unit: str = "", *, scale: float = 1.0) -> str:
    """``scale * x`` at ``digits`` significant digits; ``inf``, ``-inf``, ``nan``; ``-`` for None; integers as they are."""
    if x is None:
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if scale == 1.0 and (isinstance(x, int) or (hasattr(x, "dtype") and getattr(x.dtype, "kind", "") in "iu")):
        text = str(int(x))
    else:
        f = _as_float(x)
        f = None if f is None else f * scale
        if f is None:
            return str(x)
        if math.isnan(f):
            text = "nan"
        elif math.isinf(f):
            text = "inf" if f > 0 else "-inf"
        else:
            text = f"{f:.{digits}g}"
            if "e" in text:
                mantissa, exponent = text.split("e")
                text = f"{mantissa}e{int(exponent)}"
            if text == "-0":
                text = "0"
    return f"{text} {unit}" if unit else text


def _complex(p) -> complex:
    if isinstance(p, Mapping):
        return complex(_as_float(p["re"]), _as_float(p["im"]))
    return complex(p)


def poles(values: Iterable, digits: int = 4, limit: int = 8) -> str:
    """Poles (or zeros) grouped: ``-15 (x3)``, ``-1.2 +- 3.4j``, comma-separated, slowest first.

    At most ``limit`` groups are listed, then ``(N more)``.
    """
    ps = [_complex(p) for p in values]
    groups: list[list[complex]] = []
    for p in sorted(ps, key=lambda z: (-z.real, abs(z.imag))):
        if p.imag < 0 and abs(p.imag) > _POLE_RTOL * max(abs(p), 1e-300):
            continue  # its conjugate stands for the pair
        for group in groups:
            centre = group[0]
            if abs(p - centre) <= _POLE_RTOL * max(abs(centre), abs(p), 1e-300) + 1e-300:
                group.append(p)
                break
        else:
            groups.append([p])
    parts = []
    for group in groups:
        centre = sum(group) / len(group)
        if abs(centre.imag) <= _POLE_RTOL * max(abs(centre), 1e-300):
            text = number(centre.real, digits)
        else:
            text = f"{number(centre.real, digits)} +- {number(abs(centre.imag), digits)}j"
        parts.append(text + (f" (x{len(group)})" if len(group) > 1 else ""))
    if len(parts) > limit:
        more = sum(len(g) * (2 if abs(sum(g).imag) > 0 else 1) for g in groups[limit:])
        parts = parts[:limit] + [f"and {more} more"]
    return ", ".join(parts) if parts else "none"


def polynomial(coefficients: Sequence, variable: str = "s", digits: int = 4) -> str:
    """Coefficients, highest power first, as ``0.02222 s + 1``."""
    terms = []
    degree = len(coefficients) - 1
    for k, c in enumerate(coefficients):
        c = _as_float(c)
        if c == 0.0:
            continue
        power = degree - k
        mono = "" if power == 0 else variable if power == 1 else f"{variable}^{power}"
        magnitude = number(abs(c), digits)
        body = mono if (magnitude == "1" and mono) else (f"{magnitude} {mono}" if mono else magnitude)
        terms.append(("- " if c < 0 else "+ ") + body)
    if not terms:
        return "0"
    text = " ".join(terms)
    return text[2:] if text.startswith("+ ") else "-" + text[2:]


def transfer_function(num: Sequence, den: Sequence, digits: int = 4) -> str:
    """``(10.65 s + 53.25) / (0.02222 s + 1)``, or ``order N`` when it would not fit on a line."""
    n, d = polynomial(num, digits=digits), polynomial(den, digits=digits)

    def group(poly: str) -> str:
        return f"({poly})" if " " in poly else poly

    text = n if [_as_float(c) for c in den] == [1.0] else f"{group(n)} / {group(d)}"
    if len(text) > MAX_WIDTH - 40:
        return f"order {len(den) - 1}, coefficients in --json"
    return text


def intervals(pairs: Iterable, digits: int = 4) -> str:
    """Intervals as ``(0, 7.84)``, joined by ``u``; ``none`` when empty."""
    parts = [f"({number(lo, digits)}, {number(hi, digits)})" for lo, hi in pairs]
    return " u ".join(parts) if parts else "none"


def _is_numeric(text: str) -> bool:
    head = text.split(" ")[0]
    return _as_float(head) is not None or head in ("-", "nan")


def table(rows: Sequence[Sequence], headers: Sequence[str] | None = None, *, indent: int = 2) -> list[str]:
    """Rows aligned in columns; cells already text or formatted by :func:`value`; numeric columns right-aligned."""
    cells = [[c if isinstance(c, str) else value(c) for c in row] for row in rows]
    head = list(headers) if headers is not None else None
    width_rows = cells + ([head] if head else [])
    if not width_rows:
        return []
    ncol = max(len(r) for r in width_rows)
    widths = [max(len(r[i]) if i < len(r) else 0 for r in width_rows) for i in range(ncol)]
    numeric = [all(_is_numeric(r[i]) for r in cells if i < len(r) and r[i]) and any(i < len(r) for r in cells)
               for i in range(ncol)]
    numeric[0] = False  # the first column names the row

    def line(row):
        out = []
        for i in range(ncol):
            text = row[i] if i < len(row) else ""
            out.append(text.rjust(widths[i]) if numeric[i] else text.ljust(widths[i]))
        return clip(" " * indent + "  ".join(out).rstrip())

    lines = [line(head)] if head else []
    lines += [line(row) for row in cells]
    return lines


def fields(pairs: Iterable[tuple[str, object]], *, indent: int = 0) -> list[str]:
    """``name   value`` lines with the names padded to one width (None values are skipped, long values wrapped)."""
    pairs = [(k, v if isinstance(v, str) else value(v)) for k, v in pairs if v is not None]
    width = max((len(k) for k, _ in pairs), default=0)
    lines = []
    for k, v in pairs:
        head = " " * indent + k.ljust(width) + "  "
        wrapped = textwrap.wrap(v, width=MAX_WIDTH - len(head), break_on_hyphens=False) or [""]
        lines.append((head + wrapped[0]).rstrip())
        lines += [" " * len(head) + rest for rest in wrapped[1:]]
    return lines


def clip(line: str) -> str:
    """``line`` cut to :data:`MAX_WIDTH` characters (ending in ``...`` when cut)."""
    return line if len(line) <= MAX_WIDTH else line[:MAX_WIDTH - 3] + "..."


def value(x, digits: int = 4) -> str:
    """One value as text: numbers by :func:`number`, short lists in full, long lists as their length and range."""
    if isinstance(x, Mapping):
        if set(x) == {"re", "im"}:
            return poles([x], digits)
        return ", ".join(f"{k} {value(v, digits)}" for k, v in x.items())
    if isinstance(x, str) or x is None or isinstance(x, bool):
        return number(x) if not isinstance(x, str) else x
    if hasattr(x, "tolist"):
        x = x.tolist()
    if isinstance(x, (list, tuple)):
        flat = list(_flatten(x))
        if len(flat) <= _LIST_ITEMS and len(flat) == len(x):
            return ", ".join(value(v, digits) for v in flat) if flat else "none"
        floats = [f for f in (_as_float(v) for v in flat) if f is not None and not math.isnan(f)]
        if floats:
            return f"{len(flat)} values in [{number(min(floats), digits)}, {number(max(floats), digits)}]"
        return f"{len(flat)} values"
    return number(x, digits)


def _flatten(x):
    for v in x:
        if isinstance(v, (list, tuple)):
            yield from _flatten(v)
        else:
            yield v


def _is_record_table(item) -> bool:
    """A mapping of two or more records (mappings of mostly scalars): shown as one table, a row per record."""
    return (isinstance(item, Mapping) and len(item) >= 2 and all(isinstance(r, Mapping) for r in item.values())
            and all(sum(not isinstance(v, (Mapping, list)) for v in r.values()) >= max(1, len(r) // 2)
                    for r in item.values()))


def render(payload: Mapping, *, indent: int = 0) -> list[str]:
    """A generic readable form of a payload: scalars as fields, lists of records as tables, series summarised."""
    lines: list[str] = []
    scalars = []
    for key, item in payload.items():
        label = key.replace("_", " ")
        if _is_record_table(item):
            if scalars:
                lines += fields(scalars, indent=indent)
                scalars = []
            columns = [c for c in dict.fromkeys(k for r in item.values() for k in r
                                                if not isinstance(r[k], (Mapping, list)))
                       if not all(r.get(c) == name for name, r in item.items())]  # a column repeating the row name
            lines.append(" " * indent + f"{label}:")
            lines += table([[str(name), *(r.get(c) for c in columns)] for name, r in item.items()],
                           ["", *(c.replace("_", " ") for c in columns)], indent=indent + 2)
        elif isinstance(item, Mapping) and not set(item) == {"re", "im"}:
            if scalars:
                lines += fields(scalars, indent=indent)
                scalars = []
            lines.append(" " * indent + f"{label}:")
            lines += render(item, indent=indent + 2)
        elif isinstance(item, (list, tuple)) and item and all(isinstance(r, Mapping) for r in item) \
                and not all(set(r) == {"re", "im"} for r in item):
            if scalars:
                lines += fields(scalars, indent=indent)
                scalars = []
            columns = list(dict.fromkeys(k for r in item for k in r if not isinstance(r[k], (Mapping, list))))
            lines.append(" " * indent + f"{label}:")
            lines += table([[r.get(c) for c in columns] for r in item], columns, indent=indent + 2)
        else:
            scalars.append((label, item))
    lines += fields(scalars, indent=indent)
    return lines


def loop_rows(payload: Mapping) -> list[tuple[str, str]]:
    """Field rows of a loop analysis (``LoopAnalysis`` or ``PlantLoopAnalysis`` as JSON): stability, margins, peaks."""
    return [("closed loop", "stable" if payload["stable"] else "UNSTABLE"),
            ("phase margin", f"{number(payload['phase_margin_deg'])} deg at {number(payload['crossover_rad_s'])} rad/s"),
            ("gain margins", f"{number(payload['gain_margin_db'])} dB up, {number(payload['gain_margin_lower_db'])} dB down"),
            ("peak |S|", f"{number(payload['peak_sensitivity'])} at {number(payload['peak_sensitivity_rad_s'])} rad/s"),
            ("peak |T|", number(payload["peak_complementary"])),
            ("closed-loop poles", poles(payload["closed_loop_poles"]))]


_QUOTED = re.compile(r"'[^']*'|\"[^\"]*\"")
_NUMBERS = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def note_kind(message: str) -> str:
    """The kind of a note: its text with quoted names and numbers replaced by ``#``."""
    return _NUMBERS.sub("#", _QUOTED.sub("#", message))


def note_lines(notes: Sequence[str]) -> list[str]:
    """One line per kind of note (:func:`note_kind`): the first of its kind, with the count when there are more."""
    kinds: dict[str, list[str]] = {}
    for note in notes:
        kinds.setdefault(note_kind(note), []).append(note)
    return [same[0] + (f" ({len(same)} notes of this kind; --verbose shows all)" if len(same) > 1 else "")
            for same in kinds.values()]


def warn_if_other_plant(design, where: str) -> None:
    """One note when a saved ``design`` made for its own plant (not the joint) is used ``where`` (on the joint).

    Nothing runs a design on a plant it was not designed for without saying so; a joint design (one with an
    inertia estimate) says nothing.
    """
    if design is None or design.inertia_est is not None:
        return
    import warnings

    from hinfdesign.numerics.polynomials import tf_coefficients

    warnings.warn(f"design {design.name} was designed for G = {transfer_function(*tf_coefficients(design.plant))}, "
                  f"{where}", UserWarning, stacklevel=3)
