"""The paper's experiments as named scenarios (Boulet and Hayward, Section 5).

Section 5 (OCR): "an overestimated inertia, that is I = 0.36 while I = 0.71";
the hats were lost. Two readings exist and both are provided:

- ``overestimated``: what the word says, I_hat = 0.71 overestimates I = 0.36
  (I/I_hat = 0.507, loop gain I_hat/I = 1.97); 0.71 is also the estimate the
  rest of the paper designs for;
- ``overestimated-swapped``: what the order of the numbers suggests, I_hat = 0.36
  with I = 0.71 (I/I_hat = 1.97, loop gain 0.507), which would in fact be an
  underestimate;
- ``underestimated``: I_hat = 0.2 with I = 0.71 (I/I_hat = 3.55, loop gain 0.282), unambiguous.

``nominal`` (I = I_hat = 0.71) is the reference case. A study with another
estimate runs the same experiments scaled to it (:func:`study_scenario`: every
inertia times estimate / 0.71, so each I/I_hat is the paper's). Every scenario uses the
minimum 2-norm allocation (Section 5) and the experiment-like motion of
:func:`studies.simulation.trajectories.experiment_trajectory`; every report of a scenario
carries its ``reading``.
"""

from __future__ import annotations

from dataclasses import dataclass

from hinfdesign.validation import require_choice

__all__ = ["Scenario", "SCENARIOS", "PAPER_SCENARIOS", "get_scenario", "study_scenario"]

#: The estimate Section 5's inertias are quoted for.
_PAPER_ESTIMATE = 0.71


@dataclass(frozen=True)
class Scenario:
    """True inertia I and estimate I_hat of one experiment, with how Section 5 was read."""

    name: str
    inertia: float
    inertia_est: float
    reading: str
    allocation: str = "two-norm"
    trajectory: str = "experiment"

    @property
    def ratio(self) -> float:
        """I / I_hat."""
        return self.inertia / self.inertia_est

    def to_dict(self) -> dict:
        """The scenario as a JSON-ready dict.

        Returns
        -------
        dict
        """
        return {"name": self.name, "inertia": self.inertia, "inertia_est": self.inertia_est,
                "inertia_ratio": self.ratio, "reading": self.reading, "allocation": self.allocation,
                "trajectory": self.trajectory}

    def __str__(self) -> str:
        return (f"scenario {self.name}: I = {self.inertia:g}, I_hat = {self.inertia_est:g} "
                f"(I/I_hat = {self.ratio:.3g}; {self.reading})")


SCENARIOS: dict[str, Scenario] = {s.name: s for s in (
    Scenario("nominal", 0.71, 0.71, "exact estimate, I = I_hat = 0.71"),
    Scenario("overestimated", 0.36, 0.71,
             "Section 5 'overestimated inertia' read as the word says: I_hat = 0.71 > I = 0.36"),
    Scenario("overestimated-swapped", 0.71, 0.36,
             "Section 5 'I = 0.36 while I = 0.71' read in the order of the numbers: I_hat = 0.36, I = 0.71"),
    Scenario("underestimated", 0.71, 0.2, "Section 5: underestimated inertia I_hat = 0.2 while I = 0.71"),
)}

#: The three experiments of Section 5 (the two readings of the first, and the second).
PAPER_SCENARIOS = ("overestimated", "overestimated-swapped", "underestimated")


def get_scenario(name: str) -> Scenario:
    """The scenario ``name`` (one of :data:`SCENARIOS`).

    Parameters
    ----------
    name : str
        A scenario name.

    Returns
    -------
    Scenario

    Raises
    ------
    InvalidArgumentError
        For an unknown name.
    """
    return SCENARIOS[require_choice("scenario", name, tuple(SCENARIOS))]


def study_scenario(name: str, estimate: float = _PAPER_ESTIMATE) -> Scenario:
    """The scenario ``name`` for a study whose inertia estimate is ``estimate`` (module docstring).

    For the paper's estimate 0.71 it is :func:`get_scenario`'s; otherwise every
    inertia is scaled by estimate / 0.71, which keeps the paper's ratio I/I_hat.
    """
    from hinfdesign.validation import require_positive

    scenario = get_scenario(name)
    estimate = require_positive("estimate", estimate)
    if estimate == _PAPER_ESTIMATE:
        return scenario
    k = estimate / _PAPER_ESTIMATE
    return Scenario(scenario.name, scenario.inertia * k, scenario.inertia_est * k,
                    f"{scenario.reading}; scaled to the study's estimate {estimate:g}: I = {scenario.inertia * k:.4g}, "
                    f"I_hat = {scenario.inertia_est * k:.4g} (same I/I_hat)", scenario.allocation, scenario.trajectory)
