"""Tustin export: the difference equation and state space against ``control.c2d``; the C header compiled and run.

The reference is python-control's ``c2d(K, T, "tustin")`` (which calls scipy's
generalised bilinear transform), an implementation independent of
:mod:`studies.export`'s two substitutions (state space and polynomial).
"""

import shutil
import subprocess

import control
import numpy as np
import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.paper.controllers import paper_controller
from studies.export import c_header, tustin

# Coefficients of a discretised order-1 to order-4 controller: a few hundred flops in double precision.
RTOL = 1e-9
# The direct-form recursion amplifies coefficient round-off near z = 1 (the order-4 test controller has discrete
# poles near 0.99): over 200 steps it drifts by about 4e-9 relative from the state-space response.
DIRECT_FORM_RTOL = 1e-7

CONTROLLERS = {
    "lead (Eq. 22)": paper_controller("hinf").feedback,
    "filtered PID": control.tf([2.0, 30.0, 100.0], [0.01, 1.0, 0.0]),
    "order 4": control.tf([1.0, 5.0, 20.0, 3.0, 0.5], [1.0, 12.0, 60.0, 90.0, 40.0]),
}


def _normalised_tf(system):
    tf = control.tf(system)
    num, den = np.atleast_1d(np.squeeze(tf.num[0][0])), np.atleast_1d(np.squeeze(tf.den[0][0]))
    num = np.concatenate([np.zeros(den.size - num.size), num])
    return num / den[0], den / den[0]


@pytest.mark.parametrize("name", sorted(CONTROLLERS))
@pytest.mark.parametrize("rate", [100.0, 1000.0])
def test_difference_equation_matches_control_c2d(name, rate):
    discrete = tustin(CONTROLLERS[name], rate)
    b_ref, a_ref = _normalised_tf(control.c2d(control.ss(CONTROLLERS[name]), 1.0 / rate, "tustin"))
    scale = np.max(np.abs(b_ref))
    assert np.max(np.abs(discrete.b - b_ref)) <= RTOL * scale
    assert np.max(np.abs(discrete.a - a_ref)) <= RTOL
    # the state-space form realises the same discrete transfer function
    b_ss, a_ss = _normalised_tf(control.ss(discrete.A, discrete.B, discrete.C, discrete.D, 1.0 / rate))
    assert np.max(np.abs(b_ss - b_ref)) <= RTOL * scale and np.max(np.abs(a_ss - a_ref)) <= RTOL


def test_improper_controller_is_refused():
    with pytest.raises(InvalidArgumentError, match="proper"):
        tustin(paper_controller("pid").feedback, 1000.0)


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
def test_c_header_compiles_and_its_step_response_matches_python(tmp_path):
    """Both step functions of the header, run by a C driver, against control.forced_response of control.c2d."""
    rate, steps = 1000.0, 200
    controller = CONTROLLERS["order 4"]
    (tmp_path / "ctrl.h").write_text(c_header(tustin(controller, rate, name="ctrl")))
    (tmp_path / "main.c").write_text(
        '#include <stdio.h>\n#include "ctrl.h"\n'
        "int main(void)\n{\n    ctrl_state a, b;\n    int k;\n    ctrl_reset(&a);\n    ctrl_reset(&b);\n"
        f"    for (k = 0; k < {steps}; ++k) printf(\"%.17g %.17g\\n\", ctrl_step(&a, 1.0), ctrl_step_tf(&b, 1.0));\n"
        "    return 0;\n}\n")
    subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", "-pedantic", "-o", str(tmp_path / "drv"),
                    str(tmp_path / "main.c")], check=True, capture_output=True, text=True)
    out = subprocess.run([str(tmp_path / "drv")], check=True, capture_output=True, text=True).stdout
    got = np.array([[float(v) for v in line.split()] for line in out.splitlines()])
    reference = control.c2d(control.ss(controller), 1.0 / rate, "tustin")
    expected = control.forced_response(reference, T=np.arange(steps) / rate, U=np.ones(steps)).outputs
    scale = np.max(np.abs(expected))
    assert np.max(np.abs(got[:, 0] - expected)) <= RTOL * scale
    assert np.max(np.abs(got[:, 1] - expected)) <= DIRECT_FORM_RTOL * scale
