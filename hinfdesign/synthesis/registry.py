"""``synthesize(problem, method=...)``: the one dispatch from a method name to a synthesis.

Every caller that lets a user choose the method (the command line, study
files, benchmarks, report sections) goes through :func:`synthesize`; the
methods themselves stay importable for their own options. Each returns a
:class:`~hinfdesign.synthesis.result.SynthesisResult` whose gamma is certified
on the exact problem, independently of the solver.

- ``"analytic"``: the closed-form lead controller, Eq. 22 (only for
  :func:`~hinfdesign.synthesis.problem.paper_problem` without W2, W3);
- ``"youla"``: convex synthesis over the Youla parameter (SOCP or KYP LMI);
- ``"lmi"``: full-order LMI synthesis (Gahinet and Apkarian 1994);
- ``"riccati"``: python-control's ``hinfsyn`` on the regularised problem;
- ``"auto"``: the closed form where it applies (the paper's problem with
  b = 3 omega_a); else Youla with its default warm start, which runs Riccati
  (and the problem's own basis and LMI while the basis has not converged)
  and keeps each design as a candidate (:mod:`hinfdesign.synthesis.youla.starts`);
  ``methods_tried`` lists each start with its certified gamma or why it failed.
"""

from __future__ import annotations

import time

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_choice, require_instance

__all__ = ["synthesize", "METHODS"]

METHODS = ("auto", "analytic", "youla", "lmi", "riccati")


def _analytic(problem, **options):
    from hinfdesign.paper.analytic import analytic_hinf_design
    from hinfdesign.synthesis.result import finish_result

    if problem.paper is None:
        raise InvalidArgumentError("method", "analytic", "used on the paper's problem with the Eq. 20 weight only "
                                   "(paper_problem without w2/w3); use method='youla' for other problems")
    if options:
        raise InvalidArgumentError("options", sorted(options), "none for method='analytic'")
    params = problem.paper
    started = time.perf_counter()
    design = analytic_hinf_design(omega_a=params.omega_a, b=params.b, inertia_est=params.inertia_est)
    return finish_result(method="analytic", problem=problem, controller=design.controller, solver="closed form",
                         solver_status="optimal", solver_gamma=design.gamma_star,
                         solve_seconds=time.perf_counter() - started, options={},
                         outputs={"omega_a": params.omega_a, "b": design.b})


def _youla_function():
    from hinfdesign.synthesis.youla.design import youla_synthesis
    return youla_synthesis


def _lmi_function():
    from hinfdesign.synthesis.lmi.design import lmi_synthesis
    return lmi_synthesis


def _riccati_function():
    from hinfdesign.synthesis.riccati import riccati_synthesis
    return riccati_synthesis


# The numerical methods, each as the function that imports it on first use (imports stay lazy).
_NUMERICAL = {"youla": _youla_function, "lmi": _lmi_function, "riccati": _riccati_function}


def _youla(problem, **options):
    return _youla_function()(problem, **options)


def _auto(problem, **options):
    import dataclasses

    if problem.paper is not None and not options and abs(problem.paper.b / problem.paper.omega_a - 3.0) <= 1e-12:
        return dataclasses.replace(_analytic(problem), methods_tried=("analytic",))
    # Youla's default warm start runs Riccati (and LMI when its basis does not converge) itself and
    # keeps their designs as Q = 0, so its result is the certified best; its record lists every start
    result = _youla(problem, **options)
    starts = result.outputs.get("starts") or result.options.get("starts") or ()
    name = f"{result.method}-{result.variant}" if result.variant else result.method
    return dataclasses.replace(result, methods_tried=tuple(starts) + (f"{name}: {result.gamma:.10g}",))


_COMPOSED = {"auto": _auto, "analytic": _analytic}


def synthesize(problem, *, method: str = "auto", **options):
    """Synthesise a controller for ``problem`` by ``method`` and certify it.

    Parameters
    ----------
    problem : MixedSensitivityProblem
        The weighted-sensitivity problem min ||[W1 S; W2 C S; W3 T]||_inf.
    method : {"auto", "analytic", "youla", "lmi", "riccati"}
        See the module docstring.
    **options
        Keyword options of the chosen method (e.g. ``basis_size`` for Youla,
        ``epsilon`` for LMI and Riccati); options set to ``None`` take the
        method's default.

    Returns
    -------
    SynthesisResult
        The controller, its certified gamma on the exact problem, its reduction
        and the solver's report.
    """
    from hinfdesign.synthesis.problem import MixedSensitivityProblem
    require_instance("problem", problem, MixedSensitivityProblem, "a MixedSensitivityProblem (mixed_sensitivity_problem)")
    method = require_choice("method", method, METHODS)
    options = {key: value for key, value in options.items() if value is not None}
    allowed = _allowed_options(method)
    unknown = sorted(set(options) - allowed)
    if unknown:
        raise InvalidArgumentError("options", unknown, f"options of method {method!r}"
                                   + (" (passed on to its Youla synthesis)" if method == "auto" else "") + ": "
                                   + (", ".join(sorted(allowed)) or "none"))
    from hinfdesign._convex import small_matrix_threads
    with small_matrix_threads():
        if method in _NUMERICAL:
            return _NUMERICAL[method]()(problem, **options)
        return _COMPOSED[method](problem, **options)


def _allowed_options(method: str) -> set[str]:
    """Keyword options the method accepts (read from the method's own signature).

    ``auto`` runs Youla with its warm starts, so it takes Youla's options (passed on unchanged); any other
    option is refused by name with the list of the allowed ones.
    """
    if method == "analytic":
        return set()
    import inspect
    target = _NUMERICAL["youla" if method == "auto" else method]()
    return {p.name for p in inspect.signature(target).parameters.values() if p.kind is p.KEYWORD_ONLY}
