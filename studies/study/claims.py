"""The paper's claims a study evaluates: where the paper states each, which section judges it, which roles it needs.

Every claim of :data:`PAPER_CLAIMS` appears in every report: judged from the
numbers of its section (:meth:`ClaimSpec.judged`) or listed as not evaluated
with the reason (:meth:`ClaimSpec.not_evaluated`): its section is not in the
study, failed, lacks a controller of a role it needs (``role`` in a
``[[controllers]]`` table: "h-infinity", "servo", "baseline"), or rests on a
simulated run that diverged or gave non-finite numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from studies.study.report_model import Claim

__all__ = ["ClaimSpec", "PAPER_CLAIMS", "ROLE_TEXT", "role_names", "missing_roles", "unusable_runs",
           "claims_for_section"]

#: What each role stands for, in the report's words.
ROLE_TEXT = {"h-infinity": "the H-infinity design (Section 4.2)", "servo": "the servo PID (Section 4.1)",
             "baseline": "the PD baseline of Figure 4"}


@dataclass(frozen=True)
class ClaimSpec:
    """One claim of the paper: its id, the section judging it, where the paper says it, and what it says."""

    id: str
    section: str
    source: str
    statement: str
    roles: tuple[str, ...] = ()

    def judged(self, *, measured: dict, holds: bool, reason: str, statement: str | None = None) -> Claim:
        """The claim judged on ``measured`` (``statement`` replaces the paper's when a study value enters it)."""
        return Claim(id=self.id, source=self.source, statement=statement or self.statement, measured=measured,
                     holds=bool(holds), reason=reason)

    def not_evaluated(self, reason: str, measured: dict | None = None) -> Claim:
        """The claim listed as not evaluated, with ``reason``."""
        return Claim(id=self.id, source=self.source, statement=self.statement, measured=measured or {},
                     holds=None, reason=f"not evaluated: {reason}")


PAPER_CLAIMS: dict[str, ClaimSpec] = {c.id: c for c in (
    ClaimSpec("kinematics", "kinematics", "Section 3, Eqs. 1-7",
              "Eqs. 1-2 give the actuator lengths, Eq. 3 (rho1 > rho2) or Eq. 4 (otherwise) recovers the joint "
              "angle, and Eq. 7 is the Jacobian rho_dot = J gamma_dot."),
    ClaimSpec("two_norm_no_internal_force", "allocation", "Section 3.1, Eq. 8",
              "The minimum 2-norm forces produce no internal (non-working) force: the resultant is orthogonal to "
              "the nullspace of J^T, so it all goes into joint torque."),
    ClaimSpec("inf_norm_equal_forces", "allocation", "Section 3.2, Eq. 9",
              "The minimum inf-norm forces are equal in magnitude and minimise the largest force; equivalently "
              "they maximise the output torque given actuator limits."),
    ClaimSpec("preload_nullspace", "allocation", "Section 3.3, Eq. 10",
              "The preload direction n is a unit vector in the nullspace of J^T: adding F_pl n to the 2-norm "
              "forces changes no torque."),
    ClaimSpec("pid_margins", "loops", "Section 4.1",
              "The PID's gain margin is about -18 dB (instability when the gain is decreased) and its phase "
              "margin 70 deg.", ("servo",)),
    ClaimSpec("hinf_margins", "loops", "Section 4.2",
              "The H-infinity (lead) loop has a phase margin a little more than 50 deg and an infinite gain "
              "margin.", ("h-infinity",)),
    ClaimSpec("figure4_ordering", "loops", "Figure 4, Section 4.2",
              "The H-infinity-optimal controller yields the largest sensitivity magnitude of the three designs "
              "(its bandwidth is limited to omega_a).", ("h-infinity", "servo", "baseline")),
    ClaimSpec("hinf_robust_to_inertia", "loops", "Section 4.2",
              "The H-infinity design is more robust to variations in the joint's inertia than the PID, because "
              "it has an infinite gain margin.", ("h-infinity", "servo")),
    ClaimSpec("synthesis_matches_lead", "synthesis", "Section 4.2, Eqs. 19-22",
              "The H-infinity optimal weighted sensitivity for W of Eq. 20 (b = 3 omega_a) is Eq. 21, attained by "
              "the lead controller of Eq. 22 with gamma* = 3/omega_a^2."),
    ClaimSpec("figure5_tracking", "simulation", "Section 5, Figure 5",
              "With the overestimated inertia the PID loop is stable but tracks worse than the H-infinity loop "
              "(Figure 5 against Figure 6).", ("h-infinity", "servo")),
    ClaimSpec("figure6_tracking", "simulation", "Section 5, Figure 6; Section 6",
              "With the overestimated inertia the H-infinity loop satisfactorily tracks the desired trajectory "
              "and offers better tracking than the PID.", ("h-infinity", "servo")),
    ClaimSpec("pid_underestimated_deteriorates", "simulation", "Section 5",
              "With an underestimated inertia the PID's tracking deteriorated significantly, as expected from its "
              "negative gain margin.", ("servo",)),
)}


def claims_for_section(section: str) -> tuple[ClaimSpec, ...]:
    """The claims ``section`` judges, in the catalogue's order."""
    return tuple(c for c in PAPER_CLAIMS.values() if c.section == section)


def role_names(config) -> dict[str, str]:
    """Role -> the name of the study's controller holding it."""
    return {c.role: c.name for c in config.controllers if c.role}


def missing_roles(spec: ClaimSpec, roles: dict[str, str]) -> str:
    """Why ``spec`` cannot be judged for want of roles ("" when every role it needs is held)."""
    missing = [r for r in spec.roles if r not in roles]
    if not missing:
        return ""
    return ("the study has no " + " and no ".join(f"{ROLE_TEXT[r]} (role = \"{r}\")" for r in missing)
            + " among its [[controllers]]")


def unusable_runs(runs: dict) -> str:
    """Which of ``runs`` (label -> metrics dict) diverged, did not finish stable or gave non-finite numbers ("")."""
    bad = []
    for label, metrics in runs.items():
        values = [metrics.get("rms_error_rad"), metrics.get("max_error_rad")]
        if metrics.get("verdict") != "stable":
            bad.append(f"{label} ({metrics.get('verdict', 'failed')})")
        elif not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
            bad.append(f"{label} (non-finite error)")
    return ", ".join(bad)
