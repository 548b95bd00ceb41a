"""The ``tunnelvib`` command line (argparse only; numerics live in the library, orchestration in optim.jobs).

Commands::

    tunnelvib run [--out DIR] [--quick] [--fresh] [--soil hard|soft]
    tunnelvib passby [--case H20|H25|S20|S25] [--out DIR] [--quick] [--seed N] [--fresh]
    tunnelvib info
    tunnelvib --version

``run`` is the PiP point-load job (:func:`optim.jobs.pip_point_load`), ``passby`` a train pass-by over a seed-003
case on the double-deck model (:func:`optim.passby_job.seed_passby`), ``info`` prints the built-in parameters and
the conventions.

Only argparse is imported at module level so that ``tunnelvib --help`` is instant; every command imports
what it needs when it runs.
"""
from __future__ import annotations

import argparse
import sys

__all__ = ["main", "build_parser"]

_CONVENTIONS = """\
Conventions (docs/design.md §2):
  - SI units inside; frequencies in Hz at the edges.
  - Fourier pair of seed 003 Eq. 4: fields vary as exp(i(omega t - k x)); d/dt -> i omega, d/dx -> -i k.
  - Hysteretic damping with sgn(omega): mu* = mu (1 + 2 i xi_s sgn omega), (lambda+2mu)* likewise with xi_p;
    then H(-k, -omega) = conj H(k, omega) and time signals are real.
  - Radial wavenumbers alpha = sqrt(k^2 - k_p^2), beta = sqrt(k^2 - k_s^2) with Re >= 0 (decaying, outgoing).
  - Moving frame x~ = x - v t; omega = omega~ + k v.
  - Vertical displacements of rails, floor, wheels, absorbers positive downward; soil receivers at angle theta
    from the horizontal (theta = pi/2 straight up); cylindrical components (r, theta, x), u_r outward.
  - Soil tractions are stored as t = sigma . e_r (the outer region acting on the inner one). The power
    flowing outward through a circle of radius r is P = -1/2 Re (closed integral of t . conj(i omega u) r dtheta),
    positive = leaving the tunnel. Seed 003 Eq. 31 uses tau = -sigma . e_r (the inner region acting on the
    outer one), so v . tau = -v . t (docs/theory.md §7.1).
  - Insertion loss IL = 10 log10(E/E'), positive = improvement.
  - Levels: velocity Green's functions in dB re 1 m N^-1 s^-1; energy in dB re 1 J; power in dB re 1 W."""


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("tunnelvib")
    except PackageNotFoundError:
        return "unknown (not installed)"


class _VersionAction(argparse.Action):
    """--version that looks the version up only when asked (keeps the import of this module light)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"tunnelvib {_version()}")
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``tunnelvib``."""
    p = argparse.ArgumentParser(
        prog="tunnelvib",
        description="2.5D prediction of railway vibration from (double-deck) tunnels.",
    )
    p.add_argument("--version", action=_VersionAction, help="print the package version and exit")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    run = sub.add_parser(
        "run",
        help="compute and plot the built-in default case",
        description="PiP tunnel-soil response of the seed tunnel (seed 003 Table 2) to a unit vertical point "
        "load at the invert: (k, f) map of the soil mobility at r = 12 m, point mobilities at x = 0, and the "
        "power balance. Results are cached per frequency chunk in OUT/cache; a rerun resumes.",
    )
    run.add_argument("--out", default="tunnelvib_out", metavar="DIR",
                     help="output directory (default: tunnelvib_out/)")
    run.add_argument("--quick", action="store_true", help="coarse grids (a few seconds), for tests")
    run.add_argument("--fresh", action="store_true", help="ignore the cache and recompute everything")
    run.add_argument("--soil", choices=("hard", "soft"), default="hard",
                     help="soil of seed 003 Table 1 (default: hard)")
    pb = sub.add_parser(
        "passby",
        help="train pass-by over a seed-003 case on the 2.5D double-deck model (seed Figs. 8-10, 16, 17)",
        description="Moving-frame Green's functions of the double-deck model, FRA rail profiles, wheel/rail "
        "forces of the seed's two-car train and the pass-by at x = 0 of rail 1, the floor at y = 3.55 m and the "
        "soil receiver s10 (r = 12 m, theta = pi/2). Green's functions are cached in OUT/cache.",
    )
    pb.add_argument("--case", choices=("H20", "H25", "S20", "S25"), default="H25", help="seed case (default H25)")
    pb.add_argument("--out", default="tunnelvib_out", metavar="DIR", help="output directory (default: tunnelvib_out/)")
    pb.add_argument("--quick", action="store_true", help="N = 1024, dt = 1/120 s, 40 Hz band (seconds)")
    pb.add_argument("--seed", type=int, default=1, help="seed of the rail profiles (default 1)")
    pb.add_argument("--fresh", action="store_true", help="ignore the cache and recompute everything")
    sub.add_parser("info", help="print the built-in parameters with units and the conventions",
                   description="Print the built-in parameters with units and the conventions of docs/design.md §2.")
    return p


def _cmd_run(args) -> int:
    from optim.jobs import PointLoadConfig, pip_point_load

    cfg = PointLoadConfig.quick(soil=args.soil) if args.quick else PointLoadConfig(soil=args.soil)
    res = pip_point_load(cfg, args.out, fresh=args.fresh)
    print(res.summary)
    return 0


def _cmd_passby(args) -> int:
    from optim.passby_job import PassbyConfig, seed_passby

    print(seed_passby(PassbyConfig(case=args.case, quick=args.quick, seed=args.seed), args.out, fresh=args.fresh))
    return 0


def _cmd_info(args) -> int:
    from pip_tunnel.presets import HARD_SOIL, SEED_FASTENER, SEED_RAIL, SEED_TUNNEL, SOFT_SOIL

    print(f"tunnelvib {_version()}: built-in parameters (seed 003 Tables 1, 2, 4, 5)")
    for name, s in (("hard soil (Table 1)", HARD_SOIL), ("soft soil (Table 1)", SOFT_SOIL)):
        print(f"  {name}: E = {s.young:.4g} Pa, nu = {s.poisson:g}, rho = {s.density:g} kg/m^3, "
              f"xi_p = {s.damping_p:g}, xi_s = {s.damping_s:g} (damping ratios, loss factor 2 xi); "
              f"c_p = {s.p_speed:.1f} m/s, c_s = {s.s_speed:.1f} m/s")
    t = SEED_TUNNEL
    print(f"  tunnel lining (Table 2): E = {t.young:.4g} Pa, nu = {t.poisson:g}, rho = {t.density:g} kg/m^3, "
          f"thickness h = {t.thickness:g} m, inner radius = {t.inner_radius:g} m, mid-surface radius "
          f"a = {t.mean_radius:g} m (soil attached there), loss factor = {t.loss_factor:g}")
    r = SEED_RAIL
    print(f"  rail (Table 4): E = {r.young:.4g} Pa, rho = {r.density:g} kg/m^3, A = {r.area:g} m^2, "
          f"I = {r.inertia:g} m^4")
    fa = SEED_FASTENER
    print(f"  fastener (Table 5): k_f = {fa.stiffness:.4g} N/m^2, c_f = {fa.damping:.4g} N s/m^2 (per m of rail)")
    print("  default run: unit radial point load (1 N) at the invert (theta0 = -pi/2), soil receivers at r = 12 m, "
          "theta = 0, pi/4, pi/2; 1-80 Hz; map k in [-3, 3] rad/m")
    print(_CONVENTIONS)
    return 0


_COMMANDS = {"run": _cmd_run, "passby": _cmd_passby, "info": _cmd_info}


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``tunnelvib`` console script; returns the exit code (argparse errors exit 2)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return _COMMANDS[args.command](args)
    except ValueError as exc:  # invalid parameters reported by the library: a message, not a traceback
        print(f"tunnelvib {args.command}: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
