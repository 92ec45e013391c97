"""Values each flag's type admits but the command cannot use: refused by the flag's name, before computing.

Each row is (argv, the name the one error line must contain). Sizes beyond the
machine are judged by :mod:`studies.resources` from the run's own estimate,
so they are refused at once instead of running for hours or being killed for
memory; the rows say which estimate refuses them.
"""

from __future__ import annotations

import pytest

from tests.reliability.harness import assert_refused, run

DEEP = "(" * 200 + "s" + ")" * 200

CASES = [
    # allocate: geometry, angle range, blend weight, limits (Sec. 3)
    (["allocate", "--angle", "5", "--torque", "1"], "--angle"),
    (["allocate", "--angle", "-2", "--torque", "1"], "--angle"),
    (["allocate", "--angle", "0.1"], "--angle"),
    (["allocate", "--angle", "0.1", "--torque", "1", "--blend", "2"], "--blend"),
    (["allocate", "--angle", "0.1", "--torque", "1", "--blend", "-0.5"], "--blend"),
    (["allocate", "--angle", "0.1", "--torque", "1", "--blend", "0.5", "--fmax", "1"], "--blend"),
    (["allocate", "--angle", "0.1", "--torque", "1", "--psi", "4"], "--psi"),
    (["allocate", "--angle", "0.1", "--torque", "1", "--psi", "0"], "--psi"),
    (["allocate", "--angle", "0.1", "--torque", "1", "--crank", "-1"], "--crank"),
    (["allocate", "--angle", "0.1", "--torque", "1", "--crank", "0"], "--crank"),
    (["allocate", "--angle", "0.1", "--torque", "1", "--min-length", "-0.2"], "--min-length"),
    (["allocate", "--angle", "0.1", "--torque", "1", "--fmin", "10", "--fmax", "1"], ("--fmin", "--fmax")),
    (["allocate", "--angle", "0.1", "--torque", "1", "--out", "x.csv"], "--out"),
    (["allocate", "--angle", "0.1", "--torque", "1", "--method", "bogus"], "--method"),
    # synth: expressions, basis, pole
    (["synth", "--w2", "1.2.3"], "--w2"),
    (["synth", "--w2", DEEP], "--w2"),
    (["synth", "--w3", "s^0.5"], "--w3"),
    (["synth", "--w1", "__import__('os')"], "--w1"),
    (["synth", "--w2", "1e300*s/(s+1)"], "--w2"),
    (["synth", "--w2", "s^3"], "--w2"),                       # improper
    (["synth", "--basis", "100000"], "--basis"),              # MAX_BASIS_SIZE
    (["synth", "--basis-pole", "1e-3"], "--basis-pole"),      # BASIS_POLE_RANGE x omega0
    (["synth", "--basis-pole", "1e100"], "--basis-pole"),
    (["synth", "--omega-a", "1e-140"], "--omega-a"),          # OMEGA_A_RANGE (Eq. 20's coefficients overflow)
    (["synth", "--omega-a", "1e100"], "--omega-a"),
    (["synth", "--b-ratio", "1e100"], "--b-ratio"),           # B_RANGE
    (["robust", "--inertia-range", "0.5:1", "--omega-a", "1e100"], "--omega-a"),
    (["design", "--omega-a", "1e-100"], "--omega-a"),
    (["synth", "--method", "analytic", "--w1", "1/s"], "--method"),
    # simulate, sweep, montecarlo, robust: sizes (studies.resources) and ranges
    (["simulate", "--rate", "1e9"], "--rate"),                # 1e10 steps: memory
    (["simulate", "--duration", "0.0005"], "--duration"),     # fewer than two samples
    (["simulate", "--duration", "-1"], "--duration"),
    (["simulate", "--coulomb", "-1", "--duration", "0.01"], "--coulomb"),
    (["simulate", "--noise", "-1", "--duration", "0.01"], "--noise"),
    (["simulate", "--scenario", "bogus"], "scenario"),
    (["simulate", "--trajectory", "csv", "--duration", "0.01"], "--csv"),
    (["sweep", "--points", "100000000"], "--points"),         # memory
    (["sweep", "--frequencies", "100000000"], "--frequencies"),
    (["sweep", "--points", "1"], "--points"),
    (["sweep", "--simulate", "--sim-points", "1000000000"], "--sim-points"),  # time, before 8 GB of ratios
    (["montecarlo", "--samples", "2", "--workers", "100000", "--duration", "0.01"], "--workers"),
    (["montecarlo", "--samples", "2", "--workers", "2", "--executor", "serial", "--duration", "0.01"], "--workers"),
    (["montecarlo", "--samples", "2", "--executor", "dask", "--workers", "100000", "--duration", "0.01"],
     "--workers"),
    (["robust", "--inertia-range", "0.5:1", "--method", "structured", "--starts", "1000000"], "--starts"),
    (["sweep", "--ratio-min", "10", "--ratio-max", "1"], "--ratio-max"),
    (["montecarlo", "--samples", "10000000"], "--samples"),   # time
    (["montecarlo", "--samples", "2", "--ratio-min", "5", "--duration", "0.01"], ("--ratio-max", "--ratio-min")),
    (["montecarlo", "--samples", "2", "--bandwidth-spread", "1", "--duration", "0.01"], "--bandwidth-spread"),
    (["montecarlo", "--samples", "2", "--coulomb-max", "-1", "--duration", "0.01"], "--coulomb-max"),
    (["montecarlo", "--samples", "2", "--scheduler", "tcp://127.0.0.1:1", "--duration", "0.01"], "--scheduler"),
    (["robust", "--inertia-range", "0.5:1", "--simulate-points", "100000"], "--simulate-points"),
    (["robust", "--inertia-range", "0.5:1", "--simulate-points", "-1"], "--simulate-points"),
    (["robust", "--inertia-range", "2:1"], "--inertia-range"),
    (["robust", "--inertia-range", "nan:1"], "--inertia-range"),
    (["robust", "--inertia-range", "1e-320:1"], "--inertia-range"),
    (["bench", "sim", "--cases", "bogus"], "--cases"),
    (["bench", "sim", "--cases", ","], "--cases"),
    (["compare", "--scenarios", ","], "--scenarios"),
    (["compare", "--scenarios", "bogus"], "bogus"),
    (["compare", "--controllers", "hinf"], "--controllers"),
    (["frobnicate"], "frobnicate"),
    (["design", "--controller", "lqr"], "--controller"),
    # plants and weights above the order the numerics resolve (hinfdesign.validation.MAX_SYSTEM_ORDER = 20),
    # refused when the problem is built, before any synthesis
    (["synth", "--plant", "1/((s+1)^64*(s+1)^64*(s+1)^64*(s+1)^8)"], "--plant"),
    (["synth", "--plant", "1/s^64"], "--plant"),
    (["synth", "--plant", "1/(s+1)^21", "--w1", "1/(s+1)"], "--plant"),
    (["synth", "--plant", "1/s^2", "--w1", "1/(s+1)^21"], "--w1"),
    (["synth", "--w2", "1/(s+2)^30"], "--w2"),
    (["synth", "--plant", "0"], "--plant"),
    # expressions named by their flag, not by the parser's argument
    (["analyze", "--plant", "1/s", "--controller", "1.2.3"], "--controller"),
    (["analyze", "--plant", "1/s(", "--controller", "1"], "--plant"),
    (["analyze", "--plant", "__import__('os')", "--controller", "1"], "--plant"),
]


@pytest.mark.parametrize("argv, names", CASES, ids=[" ".join(c[0])[:60] for c in CASES])
def test_unusable_value_is_refused_by_name(argv, names, capsys):
    assert_refused(run(argv, capsys), names)


def test_unreachable_dask_scheduler_is_refused_within_its_timeout(capsys):
    import time

    from studies.montecarlo.executors import DASK_CONNECT_SECONDS

    pytest.importorskip("distributed")
    started = time.perf_counter()
    answer = run(["montecarlo", "--samples", "1", "--duration", "0.01", "--executor", "dask",
                  "--scheduler", "tcp://127.0.0.1:1"], capsys)
    assert_refused(answer, "--scheduler")
    assert time.perf_counter() - started < DASK_CONNECT_SECONDS + 10.0  # was 30 s of retries


def test_unstable_synthesis_exits_1_not_0(monkeypatch, capsys):
    # A design whose certificate says the closed loop is unstable is a failed design (exit 1), never a result.
    # Certified on the paper's problem, C = -1 makes 1 + C G = 1 - 1/(I s^2) vanish at s = +1/sqrt(I) > 0.
    import dataclasses

    import control

    from hinfdesign.synthesis import registry
    from hinfdesign.synthesis.result import certify

    real = registry.synthesize

    def unstable(problem, **kw):
        result = real(problem, **kw)
        return dataclasses.replace(result, certificate=certify(problem, control.tf([-1.0], [1.0])))

    monkeypatch.setattr(registry, "synthesize", unstable)
    answer = run(["synth", "--method", "analytic"], capsys)
    assert_refused(answer, "does not stabilise", status=1)


def test_an_allocation_no_estimate_foresaw_is_one_line_exit_2(monkeypatch, capsys):
    from studies.cli.commands import design

    def too_big(args):
        raise MemoryError("Unable to allocate 7.28 TiB")

    monkeypatch.setattr(design, "_run", too_big)
    assert_refused(run(["design"], capsys), "out of memory")


def test_a_chunk_larger_than_the_samples_is_sized_as_the_samples(capsys):
    # montecarlo --chunk-size 10^12 with 2 samples runs two joints in one chunk: nothing to refuse.
    answer = run(["montecarlo", "--samples", "2", "--chunk-size", "1000000000000", "--duration", "0.01",
                  "--executor", "serial", "--no-progress", "--controllers", "pd", "--json"], capsys)
    assert answer.status == 0, answer.err
    assert answer.json()["samples"] == 2
