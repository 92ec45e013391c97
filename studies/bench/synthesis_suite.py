"""The synthesis reference suite: SISO mixed-sensitivity H-infinity problems with sources and reference values.

    gamma_opt = min over internally stabilising proper C of
                || [W1 S; W2 C S; W3 T] ||_inf,   S = 1/(1+GC), T = 1-S,

(absent weights are dropped from the stack).  Every transfer function is a
(num, den) pair of coefficient tuples, highest power first.  All weights are
proper; W3 is never improper (a high-frequency pole is used instead).

Categories (each problem also names its category at the start of
`derivation`):

  [interp]   closed-form optima from interpolation theory (maximum modulus /
             Nevanlinna-Pick), exact numbers from the formula.       (11)
  [textbook] Skogestad & Postlethwaite, Multivariable Feedback Control,
             Example 2.11 and its second design.                      (3)
  [peer]     SISO H-infinity problems taken from the tests / examples of
             python-control and RobustAndOptimalControl.jl.           (3)
  [plant]    lightly damped, unstable, integrating, DC-motor and
             Pade-delay plants with S/KS and S/KS/T stacks.           (9)
  [paper]    Boulet and Hayward's G = 1/(I s^2) with W of Eq. 20 and
             b != 3 omega_a (hinfdesign.paper.analytic, item 4).       (3)

The flexible-structure family (:func:`suite_family`, ``"flexible"``) is
kept beside these: double integrators, lags and unstable bodies with one to
four lightly damped modes (:mod:`studies.bench.flexible_family`).

reference_kind:
  "attained"  the exact optimum is attained by some stabilising C;
  "infimum"   the value is the infimum, only approached (never attained);
  "peer"      best certified value of a numerical peer method: bisection on
              the 2-Riccati (Glover-Doyle / ZDG Thm 17.1) conditions to a
              relative bracket of 1e-9, certified from above by the norm
              achieved by a closed-loop-stable central controller (dense
              grid + local refinement).  Trust about 1e-6 relative unless
              the derivation says otherwise.  Whether such an optimum is
              attained is not claimed.

The interpolation and peer numbers were reproduced by an independent scipy
implementation (closed forms, Pick matrices, 2-Riccati bisection); the data
need nothing but the standard library. :func:`suite_problem` poses one as a
:class:`~hinfdesign.synthesis.problem.MixedSensitivityProblem`.
"""
from __future__ import annotations

from dataclasses import dataclass

TF = tuple  # (num, den)


@dataclass(frozen=True)
class ReferenceProblem:
    """One SISO problem of the suite: data as (num, den) tuples, highest power first; None for an absent weight.

    ``reference_gamma`` is the optimum (``reference_kind`` "attained" or "infimum") or a peer's certified
    value ("peer"); ``source`` cites where the problem comes from, ``derivation`` how the value is obtained
    (it starts with the category in brackets).
    """

    name: str
    plant: tuple[tuple[float, ...], tuple[float, ...]]
    w1: tuple | None
    w2: tuple | None
    w3: tuple | None
    reference_gamma: float
    reference_kind: str
    source: str
    derivation: str


# ---------------------------------------------------------------- helpers --
def _wp(M: float, wb: float, A: float) -> TF:
    """S&P performance weight  (s/M + wb) / (s + wb*A)."""
    return ((1.0 / M, float(wb)), (1.0, wb * A))


def _sq(p: tuple) -> tuple:
    a, b = p
    return (a * a, 2 * a * b, b * b)


# exp(-0.1 s), (2,2) Pade: (1 - Ts/2 + (Ts)^2/12)/(1 + Ts/2 + (Ts)^2/12), T = 0.1
_PADE_NUM = (0.01 / 12.0, -0.05, 1.0)
_PADE_DEN = (0.01 / 12.0, 0.05, 1.0)
_PADE_LAG_DEN = (0.01 / 12.0, 0.05 + 0.01 / 12.0, 1.05, 1.0)   # pade_den * (s+1)

_W_A = ((0.5, 1.0), (1.0, 0.01))          # (s/2 + 1)/(s + 0.01)
_G_SP211 = ((200.0,), (0.025, 1.0025, 10.1, 1.0))   # 200/((10s+1)(0.05s+1)^2)
_M, _WB, _A = 1.5, 10.0, 1e-4
_W1_SP211 = _wp(_M, _WB, _A)                          # (s/1.5+10)/(s+1e-3)
_SQM = _M ** 0.5

# makeweight(1e-3, 10, 10) of RobustAndOptimalControl.jl (src/weights.jl):
#   p = 10*sqrt((10^2-1)/(1-1e-6)),  W = (10 s + 1e-3 p)/(s + p); Wu = 0.01 W
_P_MW = 10.0 * (99.0 / (1.0 - 1e-6)) ** 0.5

_SP = ("Skogestad & Postlethwaite, Multivariable Feedback Control, 2nd ed. "
       "(Wiley 2005)")
_PEERNOTE = ("[method] an independent scipy implementation: bisection on the ZDG Thm 17.1 2-Riccati "
             "conditions (rel. bracket 1e-9); central controller at "
             "gamma_hi(1+1e-6..1e-3) closes a stable loop whose norm on a "
             "20000-point log grid + scipy refinement is <= the certified "
             "upper bound quoted.")

REFERENCE_PROBLEMS: tuple[ReferenceProblem, ...] = (
    # ================================================================ interp
    ReferenceProblem(
        name="interp_rhp_zero_biproper_s",
        plant=((1.0, -2.0), (1.0, 3.0)),
        w1=((0.5, 1.0), (1.0, 1e-3)),
        w2=None, w3=None,
        reference_gamma=0.9995002498750625,
        reference_kind="attained",
        source=_SP + ", Ch. 5, Thm 5.3 (maximum-modulus bound "
               "||wP S|| >= |wP(z)|); problem data chosen for this suite.",
        derivation="[interp] RHP zero z=2, no RHP pole, G biproper. S(z)=1 "
                   "for every stabilising C, W1 stable min-phase => by maximum "
                   "modulus ||W1 S|| >= |W1(2)| = 2/2.001. S = W1(2)/W1(s) is "
                   "stable, S(inf) = W1(2)/W1(inf) = 1.999 (finite, != 0, so "
                   "C(inf) finite) and T = 1-S vanishes at z, so the bound is "
                   "attained. gamma = 2/2.001.",
    ),
    ReferenceProblem(
        name="interp_rhp_zero_strictly_proper_s",
        plant=((1.0, -1.0), (1.0, 5.0, 6.0)),
        w1=_wp(2.0, 0.5, 1e-4),
        w2=None, w3=None,
        reference_gamma=0.9999500024998749,
        reference_kind="infimum",
        source=_SP + ", Ch. 5, Thm 5.3 (interior constraint) and "
               "S(inf)=1 for strictly proper L; data chosen for this suite.",
        derivation="[interp] G=(s-1)/((s+2)(s+3)), z=1, W1=(s/2+0.5)/(s+5e-5). "
                   "Interior constraint S(1)=1 gives ||W1 S|| >= |W1(1)| = "
                   "1/1.00005; boundary constraint S(inf)=1 gives >= |W1(inf)| "
                   "= 0.5 < |W1(1)|. The unique optimal F = W1 S is the constant "
                   "W1(1) (maximum modulus), i.e. S = W1(1)/W1 with S(inf)=2 != 1, "
                   "so the value is not attained; it is approached by rolling S "
                   "back to 1 far above the bandwidth. gamma = 1/1.00005. "
                   "Numerical check: S/KS with W2=delta -> 1.0069, 1.00054, "
                   "1.0000079 for delta=1e-2,1e-3,1e-4.",
    ),
    ReferenceProblem(
        name="interp_rhp_pole_t_only",
        plant=((1.0, 2.0), (1.0, -1.0)),
        w1=None, w2=None,
        w3=((1.0, 1.0), (0.1, 2.0)),
        reference_gamma=0.9523809523809523,
        reference_kind="attained",
        source=_SP + ", Ch. 5, Thm 5.4 (||wT T|| >= |wT(p)|, T(p)=1); "
               "data chosen for this suite.",
        derivation="[interp] T-only (W1=W2=None). RHP pole p=1, no RHP zero, G "
                   "biproper. Internal stability forces T(p)=1 => ||W3 T|| >= "
                   "|W3(1)| = 2/2.1. T = W3(1)/W3(s) is stable, T(p)=1, "
                   "T(inf) = (2/2.1)/10 != 1 (so C(inf) finite): attained. "
                   "gamma = 2/2.1. Riccati check (D12 = W3(inf)G(inf) = 10): "
                   "0.95238096.",
    ),
    ReferenceProblem(
        name="interp_rhp_zero_pole_biproper_s",
        plant=((1.0, -3.0), (1.0, -1.0)),
        w1=_W_A, w2=None, w3=None,
        reference_gamma=1.6611295681063125,
        reference_kind="attained",
        source=_SP + ", Thm 5.3 / eq. (5.41): ||wP S|| >= |wP(z)| |z+p|/|z-p| "
               "(one RHP zero z, one RHP pole p).",
        derivation="[interp] z=3, p=1, W1=(s/2+1)/(s+0.01). Write S = "
                   "Bp(s) St with Bp=(s-p)/(s+p) (S(p)=0); St(z) = 1/Bp(z) = "
                   "(z+p)/(z-p) = 2; ||W1 S|| = ||W1 St|| >= |W1(3)| * 2 = "
                   "2*2.5/3.01. Attained by S = Bp * 2 W1(3)/W1(s) (stable, "
                   "S(p)=0, S(z)=1, S(inf) = 6.64 finite, nonzero). gamma = "
                   "5/3.01. Riccati check: 1.66112957.",
    ),
    ReferenceProblem(
        name="interp_rhp_zero_pole_strictly_proper_s",
        plant=((1.0, -3.0), (1.0, 3.0, -4.0)),
        w1=_W_A, w2=None, w3=None,
        reference_gamma=1.6611295681063125,
        reference_kind="infimum",
        source=_SP + ", Thm 5.3 / eq. (5.41) plus S(inf)=1 for strictly proper G.",
        derivation="[interp] G=(s-3)/((s-1)(s+4)): same interior data as "
                   "interp_rhp_zero_pole_biproper_s, bound |W1(3)|(3+1)/(3-1) "
                   "= 5/3.01 > |W1(inf)| = 0.5. The unique optimiser has "
                   "S(inf) = 6.64 != 1, impossible for strictly proper G, so "
                   "the value is an infimum. Numerical check: W2=delta gives "
                   "1.7126, 1.66624, 1.66164 for delta=1e-2,1e-3,1e-4.",
    ),
    ReferenceProblem(
        name="interp_two_rhp_zeros_pick_s",
        plant=((1.0, -5.0, 4.0), (1.0, 5.0, 6.0)),
        w1=_W_A, w2=None, w3=None,
        reference_gamma=1.834142879773127,
        reference_kind="attained",
        source="Nevanlinna-Pick: Doyle, Francis & Tannenbaum, Feedback Control "
               "Theory (1992), Ch. 9 (Pick matrix); data chosen for this suite.",
        derivation="[interp] G=(s-1)(s-4)/((s+2)(s+3)), W1=(s/2+1)/(s+0.01). "
                   "F = W1 S must satisfy F(1)=W1(1)=1.48515, F(4)=W1(4)=0.74813. "
                   "Smallest gamma with Pick matrix [(g^2 - w_i w_j)/(z_i+z_j)] "
                   ">= 0: g^2 = lambda_max of the pencil (A2, A1), A1_ij = "
                   "1/(z_i+z_j), A2_ij = w_i w_j/(z_i+z_j). The optimal F is g "
                   "times a degree-1 Blaschke factor; S = F/W1 is stable with "
                   "S(inf) = +-g/0.5 finite nonzero (G biproper), so attained. "
                   "Riccati check: 1.83414313.",
    ),
    ReferenceProblem(
        name="interp_integrator_infinity_s",
        plant=((1.0,), (1.0, 2.0, 0.0)),
        w1=((0.5, 5.0), (1.0, 0.05)),
        w2=None, w3=None,
        reference_gamma=0.5,
        reference_kind="infimum",
        source="constructed for this suite (boundary interpolation at s=inf); "
               + _SP + ", Ch. 5.",
        derivation="[interp] G=1/(s(s+2)) (pole on the imaginary axis, no "
                   "interior RHP zero/pole). Strictly proper G => S(inf)=1 => "
                   "gamma >= |W1(inf)| = 0.5; no interior constraint. Not "
                   "attained: |W1 S| <= 0.5 means |S| <= |V|, V=(s+0.05)/(s+10); "
                   "X = S/V is bounded analytic in the RHP with |X|<=1, but "
                   "relative degree 2 of G gives S = 1 + O(s^-2) so X = 1 + "
                   "9.95/s + ... > 1 for large real s, contradiction. "
                   "Approached by pushing the roll-off up. Numerical check "
                   "(G shifted to 1/((s+1e-6)(s+2)), W2=delta): 0.971, 0.626, "
                   "0.529 for delta=1e-2,1e-3,1e-4, decreasing to 0.5.",
    ),
    ReferenceProblem(
        name="interp_rhp_pole_strictly_proper_s",
        plant=((1.0,), (1.0, -1.0)),
        w1=_W_A, w2=None, w3=None,
        reference_gamma=0.5,
        reference_kind="attained",
        source="constructed for this suite (S(p)=0 plus S(inf)=1); " + _SP + ", Ch. 5.",
        derivation="[interp] G=1/(s-1): S(1)=0 (interior, gives no positive "
                   "bound) and S(inf)=1 => gamma >= |W1(inf)| = 0.5. Attained: "
                   "F = 0.5 (s-1)/(s+1) gives S = F/W1 = (s^2-0.99s-0.01)/"
                   "(s^2+3s+2), i.e. C = (3.99 s + 2.01)/(s+0.01), closed-loop "
                   "poles -1, -2, and |W1 S| = 0.5|jw-1|/|jw+1| = 0.5 for all w. "
                   "(Relative degree 1 allows S = 1 - 3.99/s + ..., unlike the "
                   "integrator case.) Numerical check with W2=delta: 0.50158, "
                   "0.500016, 0.500003.",
    ),
    ReferenceProblem(
        name="interp_rhp_pole_zero_t_only",
        plant=((1.0, -4.0), (1.0, -1.0)),
        w1=None, w2=None,
        w3=((1.0, 1.0), (0.1, 2.0)),
        reference_gamma=1.5873015873015872,
        reference_kind="attained",
        source=_SP + ", Ch. 5, Thm 5.4: ||wT T|| >= |wT(p)| |p+z|/|p-z|.",
        derivation="[interp] T-only. p=1, z=4: T(p)=1, T(z)=0. T = Bz Tt, "
                   "Bz=(s-z)/(s+z), Tt(p) = (p+z)/(p-z) (modulus 5/3), so "
                   "||W3 T|| >= |W3(1)| 5/3 = (2/2.1)(5/3). Attained by T = Bz "
                   "(-5/3) W3(1)/W3 (T(inf) = 0.159, != 1). gamma = 100/63. "
                   "Riccati check: 1.58730159.",
    ),
    ReferenceProblem(
        name="interp_pade_delay_pick_s",
        plant=(_PADE_NUM, _PADE_LAG_DEN),
        w1=_wp(1.5, 20.0, 1e-4),
        w2=None, w3=None,
        reference_gamma=1.8015374667691235,
        reference_kind="infimum",
        source="Nevanlinna-Pick (Doyle, Francis & Tannenbaum 1992, Ch. 9); "
               "2nd-order Pade of exp(-0.1 s) times 1/(s+1); constructed for this suite.",
        derivation="[interp] G = pade2(0.1)/(s+1), RHP zeros z = 30 +- "
                   "17.3205j; W1=(s/1.5+20)/(s+2e-3). Complex Pick problem "
                   "F(z_k) = W1(z_k) = 1.16662 -+ 0.28863j: g^2 = lambda_max "
                   "of (A2, A1), A1_ij = 1/(z_i+conj z_j), A2_ij = w_i conj(w_j)/"
                   "(z_i+conj z_j) -> 1.80154 > |W1(inf)| = 0.667. G strictly "
                   "proper => S(inf)=1, but the unique optimal S = F/W1 has "
                   "|S(inf)| = g/0.667 != 1 => infimum. Numerical check with "
                   "W2=delta: 1.948, 1.8182, 1.8032.",
    ),
    ReferenceProblem(
        name="interp_infinity_dominates_attained_s",
        plant=((1.0, -0.1), (1.0, 3.0, 2.0)),
        w1=((2.0, 1.0), (1.0, 1.0)),
        w2=None, w3=None,
        reference_gamma=2.0,
        reference_kind="attained",
        source="constructed for this suite (point at infinity); " + _SP + ", Ch. 5.",
        derivation="[interp] G=(s-0.1)/((s+1)(s+2)) stable, strictly proper; "
                   "W1=(2s+1)/(s+1), |W1(jw)| increases to 2. S(inf)=1 => "
                   "gamma >= |W1(inf)| = 2, which dominates the interior bound "
                   "|W1(0.1)| = 1.0909. C = 0 (stabilising, G stable) gives "
                   "S = 1 and ||W1|| = 2: attained (the sup is reached only as "
                   "w -> inf). Numerical check with W2=delta: controllers "
                   "achieving 2.0000000 to 1e-7.",
    ),
    # ============================================================= textbook
    ReferenceProblem(
        name="sp_example_2_11_s_ks",
        plant=_G_SP211,
        w1=_W1_SP211,
        w2=((1.0,), (1.0,)),
        w3=None,
        reference_gamma=1.3659258929,
        reference_kind="peer",
        source=_SP + ", Sec. 2.8, Example 2.11 (S/KS, disturbance process, "
               "M=1.5, wB*=10, A=1e-4, Wu=1; python-control cites it as 1st ed. "
               "Example 2.11); also "
               "python-control control/tests/robust_test.py "
               "TestMixsyn.testSiso (asserts gamma = 1.37 +- 0.01, 'similar to "
               "S+P's example') and "
               "examples/robust_siso.py (design 1).",
        derivation="[textbook] " + _PEERNOTE + " Bracket [1.3659258919, "
                   "1.3659258929]; controller achieves 1.3659281 (stable). "
                   "Cross-check slycot SB10AD via control.mixsyn: 1.365925.",
    ),
    ReferenceProblem(
        name="sp_example_2_11_design2_book_s_ks",
        plant=_G_SP211,
        w1=(_sq((1.0 / _SQM, _WB)), _sq((1.0, _WB * _A ** 0.5))),
        w2=((1.0,), (1.0,)),
        w3=None,
        reference_gamma=2.1841068423,
        reference_kind="peer",
        source=_SP + ", Sec. 2.8, Example 2.11, second design wP2 = "
               "(s/M^(1/2) + wB*)^2/(s + wB* A^(1/2))^2, M=1.5, wB*=10, A=1e-4, Wu=1.",
        derivation="[textbook] " + _PEERNOTE + " Bracket [2.1841068404, "
                   "2.1841068423]; controller achieves 2.1841120 (stable). "
                   "Cross-check slycot (control.mixsyn): 2.184105.",
    ),
    ReferenceProblem(
        name="pc_robust_siso_design2_s_ks",
        plant=_G_SP211,
        w1=(_sq((1.0 / _SQM, _WB)), _sq((1.0, _WB * _A))),
        w2=((1.0,), (1.0,)),
        w3=None,
        reference_gamma=2.2082770846,
        reference_kind="peer",
        source="python-control examples/robust_siso.py, second design "
               "ws2 = (s/M**0.5+wb)**2/(s+wb*A)**2 (deliberately differs from "
               "S&P's A**0.5), wu = 1.",
        derivation="[textbook] " + _PEERNOTE + " Ill-conditioned (W1(0) = "
                   "1e8): the raw realisation alone gives spurious "
                   "infeasibility, the balanced one is used as well. Bracket "
                   "[2.2082770827, 2.2082770846]; controller achieves "
                   "2.2082889 (stable). The bracket moves by ~3e-5 with the "
                   "coefficient rounding of W1 (2.20833 for an expanded vs "
                   "factored product); slycot reports 2.208266 with a "
                   "numerically unstable closed loop. Trust ~1e-4 relative.",
    ),
    # ================================================================= peer
    ReferenceProblem(
        name="rac_hinf_example_mit_s_ks",
        plant=_G_SP211,
        w1=_W1_SP211,
        w2=((0.1,), (1.0,)),
        w3=None,
        reference_gamma=0.9233996508,
        reference_kind="peer",
        source="JuliaControl/RobustAndOptimalControl.jl examples/"
               "hinf_example_MIT.jl (G = 200/(0.025s^3+1.0025s^2+10.1s+1), "
               "WS = (s/1.5+10)/(s+1e-3), WU = 0.1), tested in "
               "test/test_hinf_design.jl 'MIT open courseware example' "
               "(gamma = 0.923430124918 +- 1e-3).",
        derivation="[peer] " + _PEERNOTE + " Bracket [0.9233996502, "
                   "0.9233996508]; controller achieves 0.9234015. slycot: "
                   "0.923399.",
    ),
    ReferenceProblem(
        name="rac_hinf_example_dc_servo_shifted_s_ks",
        plant=((11.2,), (1.0, 0.12001, 1.2e-6)),
        w1=((1.0 / 1.5, 20.0), (1.0, 2e-7)),
        w2=((1.0,), (1.0,)),
        w3=None,
        reference_gamma=4.4631885638,
        reference_kind="peer",
        source="JuliaControl/RobustAndOptimalControl.jl examples/"
               "hinf_example_DC.jl (DC servo 11.2/(s^2+0.12s) with the "
               "integrator shifted, G = 11.2/((s+0.12)(s+1e-5)), WS = "
               "(s/1.5+20)/(s+2e-7), WU = 1); same plant as "
               "test/test_high_precision_hinf.jl 'Numerical difficulties 2' "
               "(slicot value 4.4825150, atol 2e-2).",
        derivation="[peer] " + _PEERNOTE + " Bracket [4.4631885594, "
                   "4.4631885638] (python-control/slycot gives 4.4631877); "
                   "the controller is very ill-conditioned (poles -2e6, -2e-7): "
                   "the best certified stable controller achieves 4.4632336; "
                   "other back-offs give up to 4.53, so trust ~1e-4 relative. The "
                   "problem is the shifted (stable) plant, not the integrator "
                   "plant. test_hinf_design.jl's @test_broken value 2.1982 is "
                   "not an H-inf optimum of this problem.",
    ),
    ReferenceProblem(
        name="rac_manual_hinf_lightly_damped_s_ks",
        plant=((1.0,), (1.0, 0.1, 1.0)),
        w1=((0.1, 1.0), (1.0, 0.1)),
        w2=((0.1, 0.01 * 1e-3 * _P_MW), (1.0, _P_MW)),
        w3=None,
        reference_gamma=0.3124343292,
        reference_kind="peer",
        source="JuliaControl/RobustAndOptimalControl.jl test/"
               "test_manual_hinf.jl (P = 1/(s^2+0.1s+1), We = makeweight(10, "
               "1, 0.1) = (0.1s+1)/(s+0.1), Wu = 0.01 makeweight(1e-3, 10, 10); "
               "hinfpartition(P, We, Wu, []); slicot value 0.3148 atol 1e-2).",
        derivation="[peer] makeweight per src/weights.jl: W = (high s + low "
                   "p)/(s + p), p = f sqrt(((high/mag)^2-1)/(1-(low/mag)^2)), "
                   "mag = 1 here. " + _PEERNOTE + " Bracket [0.3124343290, "
                   "0.3124343292]; controller achieves 0.3124347 (the "
                   "test's slicot controller Km is quoted at 0.3148, larger). "
                   "python-control/slycot: 0.3124343.",
    ),
    # ================================================================ plant
    ReferenceProblem(
        name="plant_lightly_damped_s_ks",
        plant=((1.0,), (1.0, 0.02, 1.0)),
        w1=_wp(2.0, 0.5, 1e-3),
        w2=((0.1,), (1.0,)),
        w3=None,
        reference_gamma=0.6222624183,
        reference_kind="peer",
        source="constructed for this suite (lightly damped, unstable, integrating, delay plants) (G = 1/(s^2+0.02s+1)); "
               "weights chosen here: W1 = (s/2+0.5)/(s+5e-4), W2 = 0.1.",
        derivation="[plant] " + _PEERNOTE + " Bracket [0.6222624178, "
                   "0.6222624183]; controller achieves 0.6222631.",
    ),
    ReferenceProblem(
        name="plant_lightly_damped_s_ks_t",
        plant=((1.0,), (1.0, 0.02, 1.0)),
        w1=_wp(2.0, 0.5, 1e-3),
        w2=((0.1,), (1.0,)),
        w3=((1.0, 0.5), (0.02, 5.0)),
        reference_gamma=0.6373200496,
        reference_kind="peer",
        source="constructed for this suite (lightly damped, unstable, integrating, delay plants); weights chosen here, W3 = "
               "(s+0.5)/(0.02s+5) (0.1 at DC, 50 at high frequency).",
        derivation="[plant] " + _PEERNOTE + " Bracket [0.6373200491, "
                   "0.6373200496]; controller achieves 0.6373207.",
    ),
    ReferenceProblem(
        name="plant_unstable_s_ks",
        plant=((1.0,), (0.1, 0.9, -1.0)),
        w1=_W1_SP211,
        w2=((0.1,), (1.0,)),
        w3=None,
        reference_gamma=1.8251998542,
        reference_kind="peer",
        source="constructed for this suite (lightly damped, unstable, integrating, delay plants) (G = 1/((s-1)(0.1s+1))); "
               "W1 = S&P Ex. 2.11 weight, W2 = 0.1.",
        derivation="[plant] " + _PEERNOTE + " Bracket [1.8251998533, "
                   "1.8251998542]; controller achieves 1.8252017.",
    ),
    ReferenceProblem(
        name="plant_unstable_s_ks_t",
        plant=((1.0,), (0.1, 0.9, -1.0)),
        w1=_W1_SP211,
        w2=((0.1,), (1.0,)),
        w3=((1.0, 5.0), (0.01, 50.0)),
        reference_gamma=1.8314630572,
        reference_kind="peer",
        source="constructed for this suite (lightly damped, unstable, integrating, delay plants); W3 = (s+5)/(0.01s+50) chosen here.",
        derivation="[plant] " + _PEERNOTE + " Bracket [1.8314630563, "
                   "1.8314630572]; controller achieves 1.8314649.",
    ),
    ReferenceProblem(
        name="plant_integrator_s_ks",
        plant=((1.0,), (1.0, 1.0, 0.0)),
        w1=_wp(1.5, 1.0, 1e-4),
        w2=((0.1,), (1.0,)),
        w3=None,
        reference_gamma=0.90392928,
        reference_kind="peer",
        source="constructed for this suite (lightly damped, unstable, integrating, delay plants) (integrating plant 1/(s(s+1))); "
               "W1 = (s/1.5+1)/(s+1e-4), W2 = 0.1.",
        derivation="[plant] Imaginary-axis pole: Riccati not directly "
                   "applicable. Epsilon shift G_eps = 1/((s+eps)(s+1)): "
                   "gamma_opt(eps) = 0.9039298, 0.90392926, 0.90392931, "
                   "0.90392924, 0.90392928 for eps = 1e-2..1e-6 (flat, no "
                   "extrapolation needed beyond ~1e-8). The eps-optimal "
                   "controllers applied to the TRUE integrator plant give "
                   "stable loops with norms 0.91138, 0.90472, 0.904011, "
                   "0.9039383, 0.9039310 -> upper bounds converging to the "
                   "same limit; lower semicontinuity (any C stabilising G "
                   "stabilises G_eps for small eps) gives the matching lower "
                   "limit. Whether the optimum is attained is not claimed; "
                   "reference = limit, trust ~1e-7 relative.",
    ),
    ReferenceProblem(
        name="plant_dc_motor_speed_s_ks",
        plant=((0.01,), (0.005, 0.06, 0.1001)),
        w1=_wp(2.0, 5.0, 1e-3),
        w2=((0.1,), (1.0,)),
        w3=None,
        reference_gamma=2.0303014854,
        reference_kind="peer",
        source="DC motor speed model of the Control Tutorials for MATLAB & "
               "Simulink (Univ. Michigan, 'DC Motor Speed: System Modeling'; "
               "J=0.01, b=0.1, K=0.01, R=1, L=0.5): G = K/((Js+b)(Ls+R)+K^2); "
               "weights chosen here.",
        derivation="[plant] " + _PEERNOTE + " Bracket [2.0303014838, "
                   "2.0303014854]; controller achieves 2.0303035.",
    ),
    ReferenceProblem(
        name="plant_dc_motor_speed_s_ks_t",
        plant=((0.01,), (0.005, 0.06, 0.1001)),
        w1=_wp(2.0, 5.0, 1e-3),
        w2=((0.1,), (1.0,)),
        w3=((1.0, 10.0), (0.01, 100.0)),
        reference_gamma=2.0318575394,
        reference_kind="peer",
        source="As plant_dc_motor_speed_s_ks; W3 = (s+10)/(0.01s+100).",
        derivation="[plant] " + _PEERNOTE + " Bracket [2.0318575378, "
                   "2.0318575394]; controller achieves 2.0318596.",
    ),
    ReferenceProblem(
        name="plant_pade_delay_s_ks",
        plant=(_PADE_NUM, _PADE_LAG_DEN),
        w1=_wp(1.5, 5.0, 1e-4),
        w2=((0.1,), (1.0,)),
        w3=None,
        reference_gamma=1.1992363483,
        reference_kind="peer",
        source="constructed for this suite (lightly damped, unstable, integrating, delay plants): exp(-0.1s) as (2,2) Pade "
               "times 1/(s+1); W1 = (s/1.5+5)/(s+5e-4), W2 = 0.1.",
        derivation="[plant] " + _PEERNOTE + " Bracket [1.1992363477, "
                   "1.1992363483]; controller achieves 1.1992376.",
    ),
    ReferenceProblem(
        name="plant_pade_delay_s_ks_t",
        plant=(_PADE_NUM, _PADE_LAG_DEN),
        w1=_wp(1.5, 5.0, 1e-4),
        w2=((0.1,), (1.0,)),
        w3=((1.0, 2.0), (0.01, 20.0)),
        reference_gamma=1.2295850124,
        reference_kind="peer",
        source="As plant_pade_delay_s_ks; W3 = (s+2)/(0.01s+20).",
        derivation="[plant] " + _PEERNOTE + " Bracket [1.2295850118, "
                   "1.2295850124]; controller achieves 1.2295863.",
    ),
)


def _paper(omega_a: float, b_ratio: float, inertia: float) -> ReferenceProblem:
    """The paper's plant 1/(I s^2) and Eq. 20's W with b = b_ratio omega_a; reference b/omega_a^3."""
    b = b_ratio * omega_a
    num = (1.0 / omega_a ** 3, 3.0 / omega_a ** 2, 3.0 / omega_a, 1.0)  # (s/omega_a + 1)^3
    attained = b_ratio > 3.0
    return ReferenceProblem(
        name=f"paper_b_{b_ratio:g}omega_a_at_omega_a_{omega_a:g}",
        plant=((1.0,), (float(inertia), 0.0, 0.0)),
        w1=(num, (1.0 / b, 1.0, 0.0, 0.0)), w2=None, w3=None,
        reference_gamma=b / omega_a ** 3,
        reference_kind="attained" if attained else "infimum",
        source="Boulet and Hayward, Eqs. 19-21 (W of Eq. 20 with b != 3 omega_a); "
               "hinfdesign.paper.analytic, item 4.",
        derivation="[paper] S(inf) = 1 for the strictly proper plant, so gamma >= |W(inf)| = b/omega_a^3 "
                   "for every proper controller. " + (
                       "b > 3 omega_a: S = S0 (s+beta)/(s+beta+b-3 omega_a) with S0 of Eq. 21 is admissible "
                       "and |W S| <= b/omega_a^3, so the bound is attained." if attained else
                       "b < 3 omega_a: the same factor would need b - 3 omega_a > 0; the bound is approached "
                       "only as a controller pole escapes to infinity, an infimum."))


REFERENCE_PROBLEMS = REFERENCE_PROBLEMS + (
    _paper(15.0, 5.0, 0.71),
    _paper(1.0, 4.0, 1.0),
    _paper(15.0, 2.5, 0.71),
)

CATEGORY = {p.name: p.derivation[1:p.derivation.index("]")] for p in REFERENCE_PROBLEMS}

assert len({p.name for p in REFERENCE_PROBLEMS}) == len(REFERENCE_PROBLEMS)


#: The suite's families: its own problems, and the flexible structures of studies.bench.flexible_family.
FAMILIES = ("reference", "flexible", "all")


def suite_family(family: str = "reference") -> tuple:
    """The problems of ``family`` (one of ``FAMILIES``): the ``reference`` problems above, the ``flexible`` family
    (:mod:`studies.bench.flexible_family`, imported here because it builds on :class:`ReferenceProblem`), or ``all``."""
    from hinfdesign.validation import require_choice
    from studies.bench.flexible_family import FLEXIBLE_PROBLEMS

    family = require_choice("family", family, FAMILIES)
    return {"reference": REFERENCE_PROBLEMS, "flexible": FLEXIBLE_PROBLEMS,
            "all": REFERENCE_PROBLEMS + FLEXIBLE_PROBLEMS}[family]


def suite_problem(reference: ReferenceProblem):
    """The reference problem as a :class:`~hinfdesign.synthesis.problem.MixedSensitivityProblem`."""
    import control

    from hinfdesign.synthesis.problem import mixed_sensitivity_problem

    def tf(pair):
        return None if pair is None else control.tf(list(pair[0]), list(pair[1]))

    return mixed_sensitivity_problem(tf(reference.plant), w1=tf(reference.w1), w2=tf(reference.w2),
                                     w3=tf(reference.w3), label=reference.name)
