"""``jointdesign synth``: numerical H-infinity synthesis on the paper's problem (or user weights), certified.

Examples::

    jointdesign synth --method youla --omega-a 15 --json
    jointdesign synth --method lmi --epsilon 1e-3
    jointdesign synth --method youla --w2 "1e-4*(s/300+1)/(s/3000+1)"
"""

from __future__ import annotations

from studies.cli.arguments import add_json_flag, positive_float, positive_int

__all__ = ["register", "run", "METHODS"]

METHODS = ("auto", "analytic", "youla", "lmi", "riccati")


def register(subparsers) -> None:
    parser = subparsers.add_parser("synth", help="numerical H-infinity synthesis (Youla, LMI, Riccati), certified")
    parser.add_argument("--method", choices=METHODS, default="auto",
                        help="auto (default): the closed form where it applies, else Riccati and LMI starts "
                             "refined by Youla, the certified best; analytic: Eq. 22; youla: convex program over "
                             "the Youla parameter on the exact problem; "
                             "lmi: full-order Gahinet-Apkarian LMI with epsilon-shift; riccati: control.hinfsyn "
                             "on the regularised problem (comparison only)")
    parser.add_argument("--omega-a", type=positive_float, default=15.0, metavar="RAD_S",
                        help="weight corner omega_a of Eq. 20 (default 15)")
    parser.add_argument("--b-ratio", type=positive_float, default=3.0, metavar="B/OMEGA_A",
                        help="weight pole b as a multiple of omega_a (default 3, the closed-form case)")
    parser.add_argument("--inertia-est", type=positive_float, default=0.71, metavar="I_HAT",
                        help="inertia estimate of G = 1/(I_hat s^2) (default 0.71)")
    parser.add_argument("--w1", default=None, metavar="EXPR",
                        help="weight on S as an expression in s (default Eq. 20 from --omega-a and --b-ratio)")
    parser.add_argument("--w2", default=None, metavar="EXPR", help="weight on C S (control effort), e.g. "
                        "'1e-4*(s/300+1)/(s/3000+1)'")
    parser.add_argument("--w3", default=None, metavar="EXPR", help="weight on T (robustness / actuator roll-off)")
    parser.add_argument("--basis", type=positive_int, default=None, metavar="N",
                        help="youla: number of Laguerre functions (default: the problem basis, grown until the "
                             "certified gamma stops improving)")
    parser.add_argument("--basis-pole", type=positive_float, default=None, metavar="RAD_S",
                        help="youla: Laguerre pole (default: the problem's frequency scale)")
    parser.add_argument("--formulation", choices=("socp", "kyp"), default="socp",
                        help="youla: frequency-grid SOCP with cutting planes, or the bounded-real LMI")
    parser.add_argument("--epsilon", type=positive_float, default=None, metavar="E",
                        help="lmi/riccati: imaginary-axis poles shifted to -E omega0 (default 0.1 for lmi, "
                             "1e-3 for riccati)")
    parser.add_argument("--backoff", type=float, default=None, metavar="REL",
                        help="lmi: relative gamma back-off for conditioning (default 1e-2)")
    parser.add_argument("--rho", type=positive_float, default=1e-3, metavar="RHO",
                        help="riccati: control penalty regularising D12 (default 1e-3)")
    parser.add_argument("--timeout", type=positive_float, default=30.0, metavar="S",
                        help="riccati: time limit for control.hinfsyn in a subprocess (default 30 s)")
    add_json_flag(parser)
    parser.set_defaults(handler=run)


def build_problem(args):
    from hinfdesign.synthesis.problem import mixed_sensitivity_problem, paper_problem
    from hinfdesign.paper.plant import joint_plant

    b = args.b_ratio * args.omega_a
    if args.w1 is None:
        problem = paper_problem(omega_a=args.omega_a, b=b, inertia_est=args.inertia_est, w2=args.w2, w3=args.w3)
    else:
        problem = mixed_sensitivity_problem(joint_plant(args.inertia_est), w1=args.w1, w2=args.w2, w3=args.w3,
                                            label="user weights")
    closed_form = args.w1 is None and args.w2 is None and args.w3 is None and abs(args.b_ratio - 3.0) <= 1e-12
    return problem, (3.0 / args.omega_a**2 if closed_form else None)


def _synthesize(args):
    """Run the chosen method through :func:`hinfdesign.synthesize`; return (result, gamma_analytic, seconds)."""
    import time

    from hinfdesign.errors import InvalidArgumentError
    from hinfdesign.synthesis.registry import synthesize

    problem, gamma_analytic = build_problem(args)
    if args.method == "analytic" and args.w1 is not None:
        raise InvalidArgumentError("method", "analytic", "used with the Eq. 20 weight only (no --w1/--w2/--w3); "
                                   "use --method youla for other weights")
    options = {"youla": {"formulation": args.formulation, "basis_size": args.basis, "basis_pole": args.basis_pole},
               "lmi": {"epsilon": args.epsilon, "backoff": args.backoff},
               "riccati": {"epsilon": args.epsilon, "rho": args.rho, "timeout": args.timeout}}.get(args.method, {})
    started = time.perf_counter()
    result = synthesize(problem, method=args.method, **options)
    return result, gamma_analytic, time.perf_counter() - started


def run(args) -> dict:
    result, gamma_analytic, seconds = _synthesize(args)
    full = result.to_dict()
    payload = {"method": result.method, "methods_tried": list(result.methods_tried),
               "gamma": result.gamma, "gamma_lower": result.gamma_lower if result.gamma_lower > 0 else None,
               "gamma_analytic": gamma_analytic,
               "gamma_excess": None if gamma_analytic is None else result.gamma / gamma_analytic - 1.0,
               "closed_loop_stable": result.closed_loop_stable, "order": result.order,
               "order_reduced": result.reduced.order, "gamma_reduced": result.certificate_reduced.gamma,
               "reduction_error_bound": result.reduced.error_bound,
               "controller": full["controller"], "controller_reduced": full["controller_reduced"],
               "closed_loop_poles": full["closed_loop_poles"], "peak_frequency": result.certificate.peak_frequency,
               "certificate_consistent": result.certificate.consistent,
               "solver": result.solver, "solver_status": result.solver_status, "solver_gamma": result.solver_gamma,
               "solve_seconds": result.solve_seconds, "seconds": seconds,
               "options": full["options"], "history": full["history"], "notes": full["notes"],
               "summary": str(result)}
    return payload
