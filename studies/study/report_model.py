"""What a study section produces: text blocks, tables, figures and the paper's claims.

Sections build these; :mod:`studies.study.report_writer` renders the same content
as Markdown, self-contained HTML and ``results.json``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

__all__ = ["Claim", "Paragraph", "Table", "FigureRef", "SectionResult"]


@dataclass(frozen=True)
class Claim:
    """One claim of the paper, evaluated from computed numbers.

    Attributes
    ----------
    id : str
        Stable identifier (``pid_margins``, ``figure4_ordering``, ...).
    source : str
        Where the paper states it (section, equation or figure).
    statement : str
        The claim, as the paper makes it.
    measured : dict
        The numbers it was judged on.
    holds : bool or None
        The verdict; None when the claim could not be evaluated (``reason`` says why).
    reason : str
        Why, in numbers (always given; essential when ``holds`` is False or None).
    """

    id: str
    source: str
    statement: str
    measured: dict
    holds: bool | None
    reason: str

    @property
    def evaluated(self) -> bool:
        """Whether the claim was judged (``holds`` is a bool)."""
        return self.holds is not None

    @property
    def verdict(self) -> str:
        """"holds", "does not hold" or "not evaluated"."""
        return "not evaluated" if self.holds is None else "holds" if self.holds else "does not hold"

    def to_dict(self) -> dict:
        """The claim as a JSON-ready dict.

        Returns
        -------
        dict
        """
        return {"id": self.id, "source": self.source, "statement": self.statement, "measured": self.measured,
                "holds": None if self.holds is None else bool(self.holds), "evaluated": self.evaluated,
                "verdict": self.verdict, "reason": self.reason}


@dataclass(frozen=True)
class Paragraph:
    text: str


@dataclass(frozen=True)
class Table:
    headers: tuple[str, ...]
    rows: tuple[tuple[Any, ...], ...]
    caption: str = ""


@dataclass(frozen=True)
class FigureRef:
    """A figure written to ``figures/<name>.png`` with its data in ``data/<name>.csv``."""

    name: str
    caption: str
    png: str
    csv: str


@dataclass(frozen=True)
class SectionResult:
    """One section of a report; ``error`` is the one-line reason when the section failed."""

    name: str
    title: str
    blocks: tuple[Paragraph | Table | FigureRef, ...] = ()
    claims: tuple[Claim, ...] = ()
    data: dict = field(default_factory=dict)
    seconds: float = 0.0
    error: str = ""
