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
    """The argument parser of ``tunnelvib``: one subcommand per registered job (:mod:`optim.registry`)."""
    from optim.registry import ALIASES, JOBS

    p = argparse.ArgumentParser(
        prog="tunnelvib",
        description="2.5D prediction of railway vibration from (double-deck) tunnels.",
    )
    p.add_argument("--version", action=_VersionAction, help="print the package version and exit")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name, job in JOBS.items():
        aliases = [a for a, target in ALIASES.items() if target == name]
        sp = sub.add_parser(name, aliases=aliases, help=job.help, description=job.description)
        if job.writes_files:
            sp.add_argument("--out", default="tunnelvib_out", metavar="DIR",
                            help="output folder, created if needed (default: tunnelvib_out/)")
            sp.add_argument("--fresh", action="store_true", help="ignore the cache and recompute everything")
        job.add_arguments(sp)
        sp.set_defaults(_job=name)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``tunnelvib`` console script; returns the exit code.

    0 success; 1 invalid parameters (reported by the library); 2 bad command line, an invalid case (file)
    (``optim.case.CaseError``) or an output folder that cannot be written; 130 interrupted (Ctrl-C: finished
    chunks stay cached, the same command resumes).
    """
    from optim.jobtools import OutputDirError, compile_notice, prepare_out_dir
    from optim.registry import get_job

    parser = build_parser()
    args = parser.parse_args(argv)
    job = get_job(args._job)
    try:
        out = prepare_out_dir(args.out) if job.writes_files else None
        config = job.config_from_args(args)
        compile_notice(job.kernels, sys.stderr)
        result = job.run(config, out, fresh=bool(getattr(args, "fresh", False)), log=sys.stderr)
    except OutputDirError as exc:
        print(f"tunnelvib {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"\ntunnelvib {args.command}: interrupted; run the same command again to resume", file=sys.stderr)
        return 130
    except ValueError as exc:  # invalid parameters reported by the library: a message, not a traceback
        print(f"tunnelvib {args.command}: error: {exc}", file=sys.stderr)
        return getattr(exc, "exit_code", 1)  # optim.case.CaseError: an invalid case (file) exits with 2
    print(result.summary)
    return 0


if __name__ == "__main__":
    sys.exit(main())
