"""Tustin export: every emitted form, compiled and run, against ``control.c2d``; the rate checks; the sampled loop.

The reference is python-control's ``c2d(K, T, "tustin")`` (which calls scipy's
generalised bilinear transform on the realisation given), an implementation
independent of :mod:`studies.export`'s balanced state space and second-order
sections; its response to an input is ``control.forced_response``.
"""

import shutil
import subprocess

import control
import numpy as np
import pytest
from scipy.linalg import block_diag

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.paper.controllers import paper_controller
from studies.c_header import c_header
from studies.export import sampled_loop, tustin, tustin_shifts

# Responses of discretised controllers of order <= 41 over 2,000 steps, in double precision: the sections and the
# state space agree with c2d to about 1e-12 relative on these well-conditioned controllers; 1e-9 is the bound.
RTOL = 1e-9
RATE = 1000.0
ORDERS = (0, 1, 2, 6, 18, 41)
STEPS = 2000

CONTROLLERS = {
    "lead (Eq. 22)": paper_controller("hinf").feedback,
    "filtered PID": control.tf([2.0, 30.0, 100.0], [0.01, 1.0, 0.0]),
    "order 4": control.tf([1.0, 5.0, 20.0, 3.0, 0.5], [1.0, 12.0, 60.0, 90.0, 40.0]),
}


def random_controller(order: int, seed: int, rate: float = RATE):
    """A stable controller in real modal form: 2x2 blocks [[-zeta w, w_d], [-w_d, -zeta w]] and 1x1 blocks [-w].

    A is normal (its blocks are scaled rotations), so its eigenvalues are perfectly
    conditioned; the poles have |s| = w log-uniform in [1, 0.05 pi rate] rad/s
    (well inside Nyquist) and damping zeta in [0.1, 0.9]; B, C, D are standard normal.
    """
    rng = np.random.default_rng(seed)
    blocks, left = [], order
    while left > 0:
        w = float(np.exp(rng.uniform(0.0, np.log(0.05 * np.pi * rate))))
        if left >= 2 and rng.random() < 0.6:
            zeta = rng.uniform(0.1, 0.9)
            wd = w * np.sqrt(1.0 - zeta**2)
            blocks.append(np.array([[-zeta * w, wd], [-wd, -zeta * w]]))
            left -= 2
        else:
            blocks.append(np.array([[-w]]))
            left -= 1
    a = block_diag(*blocks) if blocks else np.zeros((0, 0))
    return control.ss(a, rng.standard_normal((order, 1)), rng.standard_normal((1, order)),
                      rng.standard_normal((1, 1)))


def _reference_response(controller, e, rate, **c2d_options):
    reference = control.c2d(control.ss(controller), 1.0 / rate, "tustin", **c2d_options)
    if reference.nstates == 0:
        return float(np.squeeze(reference.D)) * e
    return control.forced_response(reference, U=e).outputs


def _normalised_tf(system):
    tf = control.tf(system)
    num, den = np.atleast_1d(np.squeeze(tf.num[0][0])), np.atleast_1d(np.squeeze(tf.den[0][0]))
    num = np.concatenate([np.zeros(den.size - num.size), num])
    return num / den[0], den / den[0]


@pytest.mark.parametrize("name", sorted(CONTROLLERS))
@pytest.mark.parametrize("rate", [100.0, 1000.0])
def test_difference_equation_only_up_to_order_2_and_matches_c2d(name, rate):
    discrete = tustin(CONTROLLERS[name], rate)
    if discrete.order > 2:
        assert discrete.b is None and discrete.a is None
        return
    b_ref, a_ref = _normalised_tf(control.c2d(control.ss(CONTROLLERS[name]), 1.0 / rate, "tustin"))
    assert np.max(np.abs(discrete.b - b_ref)) <= RTOL * np.max(np.abs(b_ref))
    assert np.max(np.abs(discrete.a - a_ref)) <= RTOL


def test_sections_follow_the_scipy_convention():
    """Rows [b0 b1 b2 1 a1 a2]: scipy.signal.sosfilt of them is the c2d response (gain absorbed in the sections)."""
    from scipy.signal import sosfilt

    controller = random_controller(18, seed=3)
    discrete = tustin(controller, RATE)
    assert discrete.sos.shape == (9, 6) and np.all(discrete.sos[:, 3] == 1.0)
    e = np.random.default_rng(0).standard_normal(STEPS)
    expected = _reference_response(controller, e, RATE)
    assert np.max(np.abs(sosfilt(discrete.sos, e) - expected)) <= RTOL * np.max(np.abs(expected))


@pytest.mark.parametrize("controller", [control.tf([1.0, -2 * RATE], [1.0, 10.0]),
                                        control.tf(np.polymul([1.0, -2 * RATE], [1.0, -2 * RATE]),
                                                   np.polymul([1.0, 10.0, 50.0], [1.0, 3.0, 1.0]))],
                         ids=["one zero at s = 2 rate", "two zeros at s = 2 rate"])
def test_zeros_at_the_singular_point_become_delays(controller):
    """A zero at s = c maps to z = infinity: the discrete controller is strictly proper (D = 0), and its sections
    must delay by one sample per such zero, not advance (scipy's zpk2sos completes zeros at z = 0)."""
    from scipy.signal import sosfilt

    discrete = tustin(controller, RATE)
    assert abs(discrete.D[0, 0]) <= 1e-12 * np.max(np.abs(discrete.sos[:, :3]))
    e = np.random.default_rng(2).standard_normal(300)
    expected = _reference_response(controller, e, RATE)
    assert np.max(np.abs(sosfilt(discrete.sos, e) - expected)) <= RTOL * np.max(np.abs(expected))


def test_prewarping_matches_c2d_and_pins_its_frequency():
    """With w0 pinned, s = j w0 maps onto z = exp(j w0 T) exactly (Franklin et al. Sec. 6.3.2): zero shift."""
    from scipy.signal import sosfilt

    w0 = 2 * np.pi * 120.0
    oscillator = control.tf([1.0, 0.0], [1.0, 0.0, w0**2])  # poles at +- j w0
    shifts = tustin_shifts(oscillator, RATE, prewarp_hz=120.0)
    poles = [s for s in shifts if s.kind == "pole"]
    assert len(poles) == 2 and all(abs(s.equivalent - s.s) <= 1e-9 * w0 for s in poles)
    unwarped = [s for s in tustin_shifts(oscillator, RATE) if s.kind == "pole"]
    # without prewarping, j w0 goes to j 2 rate atan(w0 / (2 rate)) (the bilinear map's frequency warping)
    assert all(abs(s.equivalent.imag) == pytest.approx(2 * RATE * np.arctan(w0 / (2 * RATE)), rel=1e-12)
               for s in unwarped)
    controller = random_controller(6, seed=5)
    discrete = tustin(controller, RATE, prewarp_hz=50.0)
    e = np.random.default_rng(1).standard_normal(500)
    expected = _reference_response(controller, e, RATE, prewarp_frequency=2 * np.pi * 50.0)
    assert np.max(np.abs(sosfilt(discrete.sos, e) - expected)) <= RTOL * np.max(np.abs(expected))


def test_shift_of_a_real_pole_is_the_closed_form():
    """s = -a goes to z = (c - a)/(c + a), c = 2 rate, whose equivalent log(z) rate = -2 rate atanh(a / (2 rate))."""
    a = 900.0
    (pole,) = [s for s in tustin_shifts(control.tf([1.0], [1.0, a]), RATE) if s.kind == "pole"]
    assert pole.equivalent.real == pytest.approx(-2 * RATE * np.arctanh(a / (2 * RATE)), rel=1e-12)
    assert pole.relative == pytest.approx(2 * RATE * np.arctanh(a / (2 * RATE)) / a - 1, rel=1e-9)


def test_pole_beyond_nyquist_is_refused_with_the_numbers():
    with pytest.raises(InvalidArgumentError, match=r"3142 rad/s.*-4000 rad/s"):
        tustin(control.tf([1.0], [1.0, 4000.0]), RATE)


def test_pole_at_the_singular_point_is_refused_before_any_inversion():
    """A pole at s = +2 rate makes I - A T/2 singular: refused by the rate check, not by a linear-algebra error."""
    with pytest.raises(InvalidArgumentError, match="z = infinity"):
        tustin(control.tf([1.0], [1.0, -2 * RATE]), RATE)


def test_pole_at_minus_twice_the_rate_maps_to_the_origin():
    """s = -2 rate is no singular point: Tustin sends it to z = 0 (c2d agrees)."""
    controller = control.tf([3.0, 1.0], [1.0, 2 * RATE])
    discrete = tustin(controller, RATE)
    assert abs(discrete.A[0, 0]) <= 1e-15
    b_ref, a_ref = _normalised_tf(control.c2d(control.ss(controller), 1.0 / RATE, "tustin"))
    assert np.allclose(discrete.b, b_ref, rtol=RTOL, atol=0) and np.allclose(discrete.a, a_ref, rtol=0, atol=1e-15)


def test_improper_controller_is_refused():
    with pytest.raises(InvalidArgumentError, match="proper"):
        tustin(paper_controller("pid").feedback, 1000.0)


@pytest.mark.parametrize("call", [lambda: tustin("x", RATE), lambda: tustin(None, RATE),
                                  lambda: tustin(control.tf([1.0], [1.0, 1.0]), float("nan")),
                                  lambda: tustin(control.tf([1.0], [1.0, 1.0]), RATE, prewarp_hz=RATE / 2),
                                  lambda: sampled_loop(None, tustin(control.tf([1.0], [1.0, 1.0]), RATE)),
                                  lambda: sampled_loop(control.tf([1.0], [1.0, 1.0]), "k")],
                         ids=["text", "None", "NaN rate", "prewarp at Nyquist", "no plant", "no controller"])
def test_bad_arguments_raise_the_toolkit_error(call):
    with pytest.raises(InvalidArgumentError):
        call()


@pytest.mark.parametrize("rate", [20.0, 100.0, 1000.0])
def test_sampled_loop_poles_are_the_closed_form_characteristic_roots(rate):
    """The joint 1/(I s^2) held by a ZOH is T^2 (z + 1) / (2 I (z - 1)^2) (Franklin et al. Table 6.1); with the
    Tustin lead b(z)/a(z), the loop's poles are the roots of 2 I (z - 1)^2 a(z) + T^2 (z + 1) b(z)."""
    inertia, t = 0.71, 1.0 / rate
    lead = paper_controller("hinf").feedback
    discrete = tustin(lead, rate)
    b, a = _normalised_tf(control.c2d(control.ss(lead), t, "tustin"))
    characteristic = np.polyadd(np.polymul(2 * inertia * np.array([1.0, -2.0, 1.0]), a),
                                np.polymul(t**2 * np.array([1.0, 1.0]), b))
    expected = np.sort_complex(np.roots(characteristic))
    loop = sampled_loop(control.tf([1.0], [inertia, 0.0, 0.0]), discrete)
    assert np.allclose(np.sort_complex(loop.poles), expected, rtol=0, atol=1e-9)
    assert loop.spectral_radius == pytest.approx(np.max(np.abs(expected)), rel=1e-9) and loop.stable


def test_sampled_loop_of_a_too_slow_rate_is_unstable():
    """A gain k on 1/(s + 1) held by a ZOH: pole z = e^-T - k (1 - e^-T) (first-order closed form); |z| > 1 for
    k = 50 at 1 Hz, although the continuous loop (pole -51) is stable."""
    t = 1.0
    loop = sampled_loop(control.tf([1.0], [1.0, 1.0]), tustin(control.tf([50.0], [1.0]), 1.0 / t))
    assert loop.spectral_radius == pytest.approx(abs(np.exp(-t) - 50 * (1 - np.exp(-t))), rel=1e-12)
    assert not loop.stable


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
def test_every_emitted_form_compiles_and_matches_c2d(tmp_path):
    """Each order's header (cc -std=c99 -Wall -Werror -pedantic), all its step functions fed the same random input
    for 2,000 steps, against control.forced_response of control.c2d: 1e-9 relative, finite throughout."""
    e = np.random.default_rng(7).standard_normal(STEPS)
    controllers = {order: random_controller(order, seed=100 + order) for order in ORDERS}
    discretes = {order: tustin(k, RATE, name=f"k{order}") for order, k in controllers.items()}
    calls = []
    for order, d in discretes.items():
        (tmp_path / f"k{order}.h").write_text(c_header(d))
        calls += [f"k{order}_step(&s{order}, e)", f"k{order}_step_sos(&s{order}, e)"]
        calls += [f"k{order}_step_tf(&s{order}, e)"] if d.b is not None else []
        assert (d.b is not None) == (order <= 2)
    driver = ["#include <stdio.h>", *(f'#include "k{order}.h"' for order in ORDERS),
              "int main(void)", "{", "    double e;",
              *(f"    k{order}_state s{order};" for order in ORDERS),
              *(f"    k{order}_reset(&s{order});" for order in ORDERS),
              "    while (scanf(\"%lf\", &e) == 1) {",
              *(f"        printf(\"%.17g \", {call});" for call in calls),
              "        printf(\"\\n\");", "    }", "    return 0;", "}", ""]
    (tmp_path / "main.c").write_text("\n".join(driver))
    subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", "-pedantic", "-o", str(tmp_path / "drv"),
                    str(tmp_path / "main.c")], check=True, capture_output=True, text=True)
    out = subprocess.run([str(tmp_path / "drv")], input="\n".join(f"{v:.17g}" for v in e), check=True,
                         capture_output=True, text=True).stdout
    got = np.array([[float(v) for v in line.split()] for line in out.splitlines()])
    assert got.shape == (STEPS, len(calls)) and np.all(np.isfinite(got))
    column = 0
    for order in ORDERS:
        expected = _reference_response(controllers[order], e, RATE)
        forms = 3 if order <= 2 else 2
        error = np.max(np.abs(got[:, column:column + forms] - expected[:, None]), axis=0)
        assert np.all(error <= RTOL * np.max(np.abs(expected))), (order, error)
        column += forms
