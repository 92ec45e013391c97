"""The reference suite's flexible-structure family: rigid or lagging bodies with lightly damped modes.

A robot joint is a double integrator (or a real pole) with lightly damped
modes: link and transmission flexibility, the hydraulic column, the drive's
resonance. Each problem here is built from the factors

    rigid:  1/s^2 (double integrator), 1/s, 1/(s/a + 1), 1/(s - a), 1/(s^2 - a^2);
    mode:   m(s; w, z) = (s/w)^2 + 2 z s/w + 1   (natural frequency w rad/s, damping z);

non-collocated (modes in the denominator only) or collocated (each mode
preceded by an antiresonance m(s; w_z, z) with w_z below it, so poles and
zeros alternate on the axis), with an S/KS stack W1 = (s/2 + a)/(s + a/1000)
(|W1| = 1000 at low frequency, 1/2 at high, crossing 1 near 2a rad/s) and W2 a
constant or the lead 0.05 (s + 1)/(0.001 s + 1), and for one problem a W3 on T.

Reference values (``reference_kind`` "peer"): the best certified value among
this toolkit's default ``synthesize`` and ``method="lmi"``, python-control's
and GNU Octave's ``mixsyn`` (the plant's integrators moved to -1e-4 as they
require, :mod:`studies.bench.peers`), each controller certified on the exact
problem by :func:`hinfdesign.synthesis.result.certify`; the derivation names
the method that attained it. Whether the value is the optimum is not claimed.
"""

from __future__ import annotations

from studies.bench.synthesis_suite import ReferenceProblem

__all__ = ["FLEXIBLE_PROBLEMS", "mode", "polymul"]


def polymul(*polys) -> tuple:
    """The product of polynomials given as coefficient tuples, highest power first."""
    out = (1.0,)
    for p in polys:
        prod = [0.0] * (len(out) + len(p) - 1)
        for i, a in enumerate(out):
            for j, b in enumerate(p):
                prod[i + j] += a * b
        out = tuple(prod)
    return out


def mode(w: float, z: float) -> tuple:
    """(s/w)^2 + 2 z s/w + 1: a mode of natural frequency ``w`` rad/s and damping ``z``."""
    return (1.0 / w ** 2, 2.0 * z / w, 1.0)


_S2 = (1.0, 0.0, 0.0)
_S = (1.0, 0.0)
_LEAD_W2 = ((0.05, 0.05), (0.001, 1.0))


def _w1(a: float) -> tuple:
    """(s/2 + a)/(s + a/1000): |W1| = 1000 at low frequency, 1/2 at high, crossing 1 near 2a rad/s."""
    return ((0.5, float(a)), (1.0, a / 1000.0))


def _family(name, plant, w1, w2, w3, reference, method, construction) -> ReferenceProblem:
    return ReferenceProblem(
        name=f"flex_{name}", plant=plant, w1=w1, w2=w2, w3=w3, reference_gamma=reference,
        reference_kind="peer", source="Constructed (studies.bench.flexible_family): " + construction,
        derivation=f"[flexible] best certified value of the toolkit's default and LMI syntheses and of "
                   f"python-control's and Octave's mixsyn, each controller certified on the exact problem; "
                   f"attained by {method}.")

FLEXIBLE_PROBLEMS = (
    _family("one_mode_double_integrator", ((1.0,), polymul(_S2, mode(40.0, 0.01))), _w1(1.0), _LEAD_W2, None,
            0.9819611767374947, "the default synthesize (Youla)",
            "non-collocated joint 1/(s^2 m(s; 40, 0.01)), S/KS with the lead W2."),
    _family("two_modes_double_integrator", ((1.0,), polymul(_S2, mode(40.0, 0.01), mode(120.0, 0.01))),
            _w1(1.0), _LEAD_W2, None, 0.9821036190256519, "the default synthesize (Youla)",
            "non-collocated joint 1/(s^2 m(s; 40, 0.01) m(s; 120, 0.01)), S/KS with the lead W2."),
    _family("collocated_double_integrator", (mode(30.0, 0.002), polymul(_S2, mode(45.0, 0.002))),
            _w1(1.0), _LEAD_W2, None, 0.98069085602182, "the default synthesize (Youla)",
            "collocated joint m(s; 30, 0.002)/(s^2 m(s; 45, 0.002)), damping 0.002, S/KS with the lead W2."),
    _family("nonminimum_phase_double_integrator", ((-1.0 / 8.0, 1.0), polymul(_S2, mode(50.0, 0.01))),
            _w1(1.0), _LEAD_W2, None, 1.062513852672337, "the default synthesize (Youla)",
            "non-minimum-phase joint (1 - s/8)/(s^2 m(s; 50, 0.01)), S/KS with the lead W2."),
    _family("three_modes_real_pole", ((1.0,), polymul((1.0, 1.0), mode(133.2, 0.01), mode(33.0, 0.05),
                                                       mode(26.6, 0.002))),
            _w1(3.0), _LEAD_W2, None, 1.1579565557098683, "python-control's mixsyn",
            "lagging body 1/((s + 1) m(s; 133.2, 0.01) m(s; 33, 0.05) m(s; 26.6, 0.002)), S/KS, W1 corner 6 rad/s."),
    _family("four_modes_real_pole", ((1.0,), polymul((1.0, 0.5), mode(20.0, 0.005), mode(55.0, 0.02),
                                                      mode(110.0, 0.001), mode(190.0, 0.05))),
            _w1(1.0), ((0.02,), (1.0,)), None, 0.5404704898310516, "python-control's mixsyn",
            "lagging body 1/((s + 0.5) m(s; 20, 0.005) m(s; 55, 0.02) m(s; 110, 0.001) m(s; 190, 0.05)), "
            "damping 1e-3 to 0.05, S/KS with W2 = 0.02."),
    _family("unstable_pole_mode", ((1.0,), polymul((1.0, -2.0), mode(60.0, 0.005))),
            _w1(3.0), _LEAD_W2, None, 2.265500132811002, "the default synthesize (Youla)",
            "unstable body 1/((s - 2) m(s; 60, 0.005)), S/KS with the lead W2."),
    _family("pendulum_flexible", ((1.0,), polymul((1.0, 0.0, -4.0), mode(80.0, 0.002))),
            _w1(3.0), _LEAD_W2, None, 7.400441675942636, "the default synthesize (Youla)",
            "inverted pendulum with a flexible mode 1/((s^2 - 4) m(s; 80, 0.002)), S/KS with the lead W2."),
    _family("two_mass_damped", (mode(20.0, 0.1), polymul(_S2, mode(35.0, 0.1))),
            _w1(1.0), ((0.1,), (1.0,)), None, 0.7840505076380972, "the default synthesize (Youla)",
            "collocated two-mass drive m(s; 20, 0.1)/(s^2 m(s; 35, 0.1)), damping 0.1, S/KS with W2 = 0.1."),
    _family("integrator_lag_mode", ((1.0,), polymul(_S, (1.0, 1.0), mode(25.0, 0.001))),
            _w1(0.5), _LEAD_W2, None, 0.7273783947738788, "the default synthesize (Youla)",
            "velocity-driven body 1/(s (s + 1) m(s; 25, 0.001)), damping 1e-3, S/KS with the lead W2."),
    _family("joint_lag_mode", ((1.0,), polymul((0.71, 0.0, 0.0), (1.0 / 314.0, 1.0), mode(200.0, 0.005))),
            ((0.5, 15.0), (1.0, 0.015)), ((0.01,), (1.0,)), None, 1.6670291000047663, "the default synthesize (Youla)",
            "the paper's joint 1/(0.71 s^2) with a 50 Hz lag and a mode, 1/(0.71 s^2 (s/314 + 1) "
            "m(s; 200, 0.005)), W1 = (s/2 + 15)/(s + 0.015), W2 = 0.01."),
    _family("double_integrator_s_ks_t", ((1.0,), polymul(_S2, (1.0 / 100.0, 1.0), mode(70.0, 0.02))),
            _w1(1.0), ((0.05,), (1.0,)), ((1.0, 2.0), (0.01, 20.0)), 0.7046593454977055,
            "the default synthesize (Youla)",
            "joint with a lag and a mode 1/(s^2 (s/100 + 1) m(s; 70, 0.02)), S/KS/T with "
            "W3 = (s + 2)/(0.01 s + 20)."),
    _family("collocated_two_modes", (polymul(mode(15.0, 0.005), mode(60.0, 0.005)),
                                     polymul(_S2, mode(22.0, 0.005), mode(90.0, 0.005))),
            _w1(1.0), _LEAD_W2, None, 0.9790970310378425, "the default synthesize (Youla)",
            "collocated joint m(s; 15, 0.005) m(s; 60, 0.005)/(s^2 m(s; 22, 0.005) m(s; 90, 0.005)), "
            "S/KS with the lead W2."),
    _family("stable_two_modes", ((1.0,), polymul(mode(10.0, 0.1), mode(35.0, 0.05))),
            _w1(1.0), ((0.1,), (1.0,)), None, 0.5337940748742881, "the default synthesize (Youla)",
            "stable structure 1/(m(s; 10, 0.1) m(s; 35, 0.05)) (no rigid body), S/KS with W2 = 0.1."),
)
