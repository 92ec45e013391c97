"""``jointdesign synth``: H-infinity synthesis on the paper's problem or your own plant and weights, certified."""

from __future__ import annotations

from studies.cli.arguments import add_json_flag, check_expressions, count, flags, output_file, positive_float
from studies.cli.help import examples

__all__ = ["register", "run", "text", "METHODS"]

METHODS = ("auto", "analytic", "youla", "lmi", "riccati")


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "synth", help="H-infinity synthesis (closed form, Youla, LMI, Riccati), certified",
        description="Minimise ||[W1 S; W2 C S; W3 T]||_inf for the plant G (default the joint's 1/(I_hat s^2)) "
                    "and report the controller with its certified gamma, the lower bound on the optimum and the "
                    "closed loop. Plant and weights are expressions in s, parsed without eval.",
        epilog=examples("jointdesign synth", "jointdesign synth --method youla --basis 16 --json",
                        'jointdesign synth --plant "1/(s*(s+2))" --w1 "(s/2+5)/(s+0.05)" '
                        "--save design.json",
                        'jointdesign synth --plant "50/(s*(0.02*s+1))" --w1 "(s/2+10)/(s+0.01)" --w2 0.1 '
                        "--rate 1000",
                        'jointdesign synth --method youla --w2 "1e-4*(s/300+1)/(s/3000+1)"'))
    parser.add_argument("--method", choices=METHODS, default="auto",
                        help="auto: the closed form where it applies, else Riccati and LMI starts refined by "
                             "Youla, the certified best; analytic: Eq. 22; youla: convex program over the Youla "
                             "parameter on the exact problem; lmi: full-order Gahinet-Apkarian LMI with "
                             "epsilon-shift; riccati: control.hinfsyn on the regularised problem (comparison only)")
    parser.add_argument("--plant", default=None, metavar="EXPR",
                        help="plant G(s) as an expression in s, e.g. '1/(s*(s+2))' (default 1/(I_hat s^2), Eq. 11)")
    parser.add_argument("--omega-a", type=positive_float, default=15.0, metavar="RAD_S",
                        help="weight corner omega_a of Eq. 20")
    parser.add_argument("--b-ratio", type=positive_float, default=3.0, metavar="B/OMEGA_A",
                        help="weight pole b as a multiple of omega_a (3 is the closed-form case)")
    parser.add_argument("--inertia-est", type=positive_float, default=0.71, metavar="I_HAT",
                        help="inertia estimate of G = 1/(I_hat s^2) (without --plant)")
    parser.add_argument("--w1", default=None, metavar="EXPR",
                        help="weight on S as an expression in s (default: Eq. 20 from --omega-a and --b-ratio)")
    parser.add_argument("--w2", default=None, metavar="EXPR", help="weight on C S (control effort), e.g. "
                        "'1e-4*(s/300+1)/(s/3000+1)'")
    parser.add_argument("--w3", default=None, metavar="EXPR", help="weight on T (robustness / actuator roll-off)")
    # The bound is hinfdesign.synthesis.youla.design.MAX_BASIS_SIZE (not imported here: --help stays light;
    # tests/studies/cli/test_synth.py checks that the two agree).
    parser.add_argument("--basis", type=count(64), default=None, metavar="N",
                        help="youla: number of basis functions (default: the problem basis, grown until the "
                             "certified gamma stops improving)")
    parser.add_argument("--basis-pole", type=positive_float, default=None, metavar="RAD_S",
                        help="youla: Laguerre pole (default: the problem's frequency scale)")
    parser.add_argument("--formulation", choices=("socp", "kyp"), default=None,
                        help="youla: frequency-grid SOCP with cutting planes, or the bounded-real LMI "
                             "(default: socp)")
    parser.add_argument("--epsilon", type=positive_float, default=None, metavar="E",
                        help="lmi/riccati: imaginary-axis poles shifted to -E omega0 (default 0.1 for lmi, "
                             "1e-3 for riccati)")
    parser.add_argument("--backoff", type=float, default=None, metavar="REL",
                        help="lmi: relative gamma back-off for conditioning (default 1e-2)")
    parser.add_argument("--rho", type=positive_float, default=None, metavar="RHO",
                        help="riccati: control penalty regularising D12 (default: none where D12 has full rank, "
                             "else the method's retry penalty)")
    parser.add_argument("--timeout", type=positive_float, default=None, metavar="S",
                        help="riccati: time limit in seconds for control.hinfsyn in a subprocess (default 30)")
    parser.add_argument("--gamma-tol", type=positive_float, default=None, metavar="REL",
                        help="the controller reported first, saved and exported is the lowest-order one whose "
                             "certified gamma is within REL (relative) of the full-order design's, or of the "
                             "optimum where the lower bound is exact (default 1e-3)")
    parser.add_argument("--rate", type=positive_float, default=None, metavar="HZ",
                        help="sample rate of the loop: the controller's poles stay where Tustin at HZ is faithful "
                             "(|p| <= 0.1 x Nyquist) and the sampled loop (ZOH plant, Tustin controller) is "
                             "certified (default: 1000 for the joint, the simulator's rate; none for --plant)")
    parser.add_argument("--save", default=None, metavar="DESIGN.json",
                        help="write the certified design (plant, weights, controller, gamma, certificate) here; "
                             "use it with --controller-file and 'jointdesign export'")
    add_json_flag(parser)
    parser.set_defaults(handler=run, text=text)


def build_problem(args):
    from hinfdesign.synthesis.problem import mixed_sensitivity_problem, paper_problem
    from hinfdesign.errors import InvalidArgumentError
    from hinfdesign.paper.plant import joint_plant
    from hinfdesign.paper.weights import B_RANGE, OMEGA_A_RANGE, weight_at_infinity
    from hinfdesign.synthesis.tf_expression import parse_tf

    w1, w2, w3 = (None if text is None else parse_tf(text, name=flag)
                  for flag, text in (("--w1", args.w1), ("--w2", args.w2), ("--w3", args.w3)))
    b = args.b_ratio * args.omega_a
    plant = None if args.plant is None else parse_tf(args.plant, name="--plant")
    if not OMEGA_A_RANGE[0] <= args.omega_a <= OMEGA_A_RANGE[1]:
        raise InvalidArgumentError("--omega-a", args.omega_a, f"a corner in [{OMEGA_A_RANGE[0]:g}, "
                                   f"{OMEGA_A_RANGE[1]:g}] rad/s")
    if not B_RANGE[0] <= b <= B_RANGE[1]:
        raise InvalidArgumentError("--b-ratio", args.b_ratio, f"a ratio for which b = ratio x omega_a lies in "
                                   f"[{B_RANGE[0]:g}, {B_RANGE[1]:g}] rad/s (omega_a = {args.omega_a:g})")
    weight_flag = "--omega-a" if w1 is None else "--w1"  # without --w1, W1 is Eq. 20 from --omega-a, --b-ratio
    with flags(typed=_typed(args), omega_a="--omega-a", b="--b-ratio", inertia="--inertia-est",
               inertia_est="--inertia-est", w1=weight_flag, w2="--w2", w3="--w3", plant="--plant"):
        if w1 is None and plant is None:
            problem = paper_problem(omega_a=args.omega_a, b=b, inertia_est=args.inertia_est, w2=w2, w3=w3)
        else:
            from hinfdesign.paper.weights import sensitivity_weight

            plant = joint_plant(args.inertia_est) if plant is None else plant
            w1 = sensitivity_weight(args.omega_a, b) if w1 is None else w1
            problem = mixed_sensitivity_problem(plant, w1=w1, w2=w2, w3=w3,
                                                label="user plant" if args.plant is not None else "user weights")
    closed_form = (args.w1 is None and args.plant is None and args.w2 is None and args.w3 is None
                   and abs(args.b_ratio - 3.0) <= 1e-12)
    return problem, (weight_at_infinity(args.omega_a) if closed_form else None)  # gamma* of Eq. 21


def _typed(args) -> dict:
    """The expressions as typed, by the library argument they become (quoted in refusals of their values)."""
    return {name: text for name, text in (("plant", args.plant), ("w1", args.w1), ("w2", args.w2),
                                          ("w3", args.w3)) if text is not None}


#: The loop rate assumed for a design on the joint without --rate: the simulator's (studies.simulation).
JOINT_RATE_HZ = 1000.0


def loop_rate(args) -> float | None:
    """--rate, else the simulator's rate for a design on the joint, else None (no rate checked)."""
    if args.rate is not None:
        return args.rate
    return JOINT_RATE_HZ if args.plant is None else None


def _synthesize(args):
    """Run the chosen method through :func:`hinfdesign.synthesize`; return (result, gamma_analytic, seconds).

    Only the options the user gave are passed (a method's own defaults apply otherwise), and
    --gamma-tol as the methods' ``reduction_rtol`` (the lowest-order search's tolerance,
    :mod:`hinfdesign.synthesis.order`). With a loop rate the returned controller is kept in
    its Tustin band and its sampled loop certified (:func:`hinfdesign.synthesis.order.at_rate`).
    """
    import time

    from hinfdesign.errors import InfeasibleDesignError, InvalidArgumentError
    from hinfdesign.synthesis.order import DEFAULT_GAMMA_TOL, at_rate
    from hinfdesign.synthesis.registry import synthesize

    problem, gamma_analytic = build_problem(args)
    if args.method == "analytic" and (args.w1 is not None or args.plant is not None):
        raise InvalidArgumentError("--method", "analytic", "used with the Eq. 20 weight only (no --plant/--w1/--w2/--w3); "
                                   "use --method youla for other weights")
    # Only the options the user gave: "auto" takes the closed form where it applies unless Youla options are set.
    youla = {"formulation": args.formulation, "basis_size": args.basis, "basis_pole": args.basis_pole}
    options = {"youla": youla, "auto": youla,
               "lmi": {"epsilon": args.epsilon, "backoff": args.backoff},
               "riccati": {"epsilon": args.epsilon, "rho": args.rho, "timeout": args.timeout}}.get(args.method, {})
    options = {key: value for key, value in options.items() if value is not None}
    gamma_tol = DEFAULT_GAMMA_TOL if args.gamma_tol is None else args.gamma_tol
    closed_form = args.method == "analytic" or (args.method == "auto" and gamma_analytic is not None and not options)
    if not closed_form:  # the closed form (Eq. 22) is first order: no search to tune
        options["reduction_rtol"] = gamma_tol
    started = time.perf_counter()
    with flags(typed=_typed(args), basis_size="--basis", basis_pole="--basis-pole", epsilon="--epsilon",
               backoff="--backoff", rho="--rho", timeout="--timeout", reduction_rtol="--gamma-tol",
               gamma_tol="--gamma-tol", rate_hz="--rate", w1="--w1" if args.w1 is not None else "--omega-a",
               w2="--w2", w3="--w3", plant="--plant"):
        result = synthesize(problem, method=args.method, **options)
        if not result.closed_loop_stable:
            raise InfeasibleDesignError(f"the {args.method} design does not stabilise the loop (certified gamma "
                                        f"{result.gamma:.4g}); try other --basis/--basis-pole/--epsilon values")
        rate = loop_rate(args)
        if rate is not None:
            result = at_rate(result, rate_hz=rate, gamma_tol=gamma_tol)
    return result, gamma_analytic, time.perf_counter() - started


def run(args) -> dict:
    check_expressions(**{"--plant": args.plant, "--w1": args.w1, "--w2": args.w2, "--w3": args.w3})
    output_file("--save", args.save, create_parents=True)
    result, gamma_analytic, seconds = _synthesize(args)
    full = result.to_dict()
    payload = {"method": result.method, "variant": result.variant, "methods_tried": list(result.methods_tried),
               "gamma": result.gamma, "gamma_lower": result.gamma_lower if result.gamma_lower > 0 else None,
               "gamma_lower_source": result.gamma_lower_source, "gamma_lower_exact": result.gamma_lower_exact,
               "gamma_gap": result.gamma / result.gamma_lower - 1.0 if result.gamma_lower > 0 else None,
               "gamma_analytic": gamma_analytic,
               "gamma_excess": None if gamma_analytic is None else result.gamma / gamma_analytic - 1.0,
               "closed_loop_stable": result.closed_loop_stable, "order": result.order,
               "order_reduced": result.reduced.order, "gamma_reduced": result.certificate_reduced.gamma,
               "order_search": None if result.order_search is None else result.order_search.to_dict(),
               "rate_hz": None if result.sampled is None else result.sampled.rate_hz,
               "sampled": None if result.sampled is None else result.sampled.to_dict(),
               "gamma_sampled": None if result.sampled is None else result.sampled.gamma,
               "reduction_error_bound": result.reduced.error_bound,
               "controller": full["controller"], "controller_reduced": full["controller_reduced"],
               "closed_loop_poles": full["closed_loop_poles"],
               "closed_loop_poles_reduced": result.certificate_reduced.closed_loop_poles,
               "peak_frequency": result.certificate.peak_frequency,
               "certificate_consistent": result.certificate.consistent,
               "solver": result.solver, "solver_status": result.solver_status, "solver_gamma": result.solver_gamma,
               "solve_seconds": result.solve_seconds, "seconds": seconds,
               "options": full["options"], "history": full["history"], "notes": full["notes"],
               "summary": str(result)}
    if args.save is not None:
        from studies.design_file import save_design

        expressions = {"plant": args.plant, "w1": args.w1, "w2": args.w2, "w3": args.w3}
        payload["saved"] = str(save_design(result, args.save, expressions=expressions))
    return payload


def text(payload: dict, args) -> str:
    """Gamma against its bounds, the controllers, the closed loop and the solver, in a few lines."""
    from studies.cli import text as fmt

    lower = payload["gamma_lower"]
    bound = payload["gamma_analytic"] if payload["gamma_analytic"] is not None else lower
    gap = "" if bound in (None, 0) else f" ({fmt.number(payload['gamma'] / bound - 1, 2)} above the " \
        f"{'closed-form optimum' if payload['gamma_analytic'] is not None else 'lower bound'})"
    controller, reduced = payload["controller"], payload["controller_reduced"]
    search = payload.get("order_search") or {}
    met = "" if search.get("within_tolerance", True) else \
        f"; NOT within {fmt.number(search['gamma_tol'], 2)} of the target {fmt.number(search['target'], 7)}"
    rows = [("controller", f"{_controller(reduced)} (lowest order within the gamma tolerance{met})"),
            ("certified gamma", f"{fmt.number(payload['gamma_reduced'], 7)} at order {reduced['order']}; full "
                                f"order {payload['order']} at {fmt.number(payload['gamma'], 7)}{gap}"),
            ("sampled", _sampled(payload.get("sampled"))),
            ("full order", _controller(controller)),
            ("method", f"{_method_name(payload)} ({payload['solver']} {payload['solver_status']}, "
                       f"{fmt.number(payload['seconds'], 2)} s)"),
            ("lower bound", fmt.number(lower, 7) if lower is not None else "none"),
            ("closed-form gamma*", fmt.number(payload["gamma_analytic"], 7)
             if payload["gamma_analytic"] is not None else None),
            ("peak at", fmt.number(payload["peak_frequency"], unit="rad/s")),
            ("closed loop", ("stable" if payload["closed_loop_stable"] else "UNSTABLE")
             + f", poles {fmt.poles(payload['closed_loop_poles_reduced'])} (order {reduced['order']})"),
            ("notes", "; ".join(payload["notes"]) if payload["notes"] else None),
            ("saved", payload.get("saved"))]
    return "\n".join(fmt.fields(rows))


def _method_name(payload: dict) -> str:
    """The method and, where it has one, its variant: "youla (socp)"."""
    return f"{payload['method']} ({payload['variant']})" if payload.get("variant") else payload["method"]


def _sampled(record: dict | None) -> str:
    from studies.cli import text as fmt

    if record is None:
        return "no sample rate checked (--rate HZ)"
    loop = "stable" if record["stable"] else "UNSTABLE"
    band = "" if record["in_band"] else \
        f"; a controller pole at {fmt.number(record['fastest_controller_pole'], 4)} rad/s is beyond the Tustin band"
    return (f"at {fmt.number(record['rate_hz'], 6)} Hz (ZOH plant, Tustin controller): {loop}, sampled gamma "
            f"{fmt.number(record['gamma'], 7)}{band}")


def _controller(record: dict) -> str:
    from studies.cli import text as fmt

    tf = fmt.transfer_function(record["num"], record["den"])
    # a long transfer function is summarised by its degree, which trimmed coefficients can make lower than
    # the realisation's order: name the realisation's (the certified one)
    return f"order {record['order']}, coefficients in --json" if tf.startswith("order") else \
        f"order {record['order']}: {tf}"
