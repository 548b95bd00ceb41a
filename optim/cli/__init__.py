"""The ``tunnelvib`` command line: the app layer on top of the optim library (argparse only at import).

Commands::

    tunnelvib run [CASE] [--quick] [--excitation expected|realisation] [--workers N] [--out DIR] [--fresh]
    tunnelvib pip [--quick] [--soil hard|soft] [--out DIR] [--fresh]
    tunnelvib passby [--case H20|H25|S20|S25] [--quick] [--seed N] [--out DIR] [--fresh]
    tunnelvib case [CASE] [--example] [--quick]
    tunnelvib info
    tunnelvib study STUDY.toml [--out DIR] [--dry-run] [--workers N] [--scheduler ADDRESS | --cluster local] [--fresh]
    tunnelvib study report STUDY_DIR
    tunnelvib --version

One module per job, each defining its :class:`~optim.cli.registry.Job` as ``JOB``, registered in the order of
:data:`JOB_MODULES` by :func:`load_jobs`:
``run`` the main job, absorber rows designed for a case end to end (:mod:`optim.cli.run`); ``pip`` the PiP
point-load response of the seed tunnel (:mod:`optim.cli.pip`); ``passby`` a train pass-by over a seed-003 case on
the double-deck model (:mod:`optim.cli.passby`); ``case`` checks and prints case files (:mod:`optim.cli.case`);
``info`` prints the built-in parameters and the conventions (:mod:`optim.cli.info`); ``study`` a batch study over
a parameter grid (:mod:`optim.cli.study`) and ``study report`` redraws its table and plots
(:mod:`optim.cli.report`). The job protocol is :mod:`optim.cli.registry`, the integer option types
:mod:`optim.cli.argtypes`, the first-run compile notice :mod:`optim.cli.kernels`.

This package imports the library; nothing in the library imports it. Only argparse is imported at module level
and the job modules import their numerics inside their functions, so that ``tunnelvib --help`` is instant; every
command imports what it needs when it runs.
"""
from __future__ import annotations

import argparse
import errno
import sys
import warnings
from importlib import import_module

__all__ = ["main", "build_parser", "load_jobs", "JOB_MODULES"]

#: the job modules, in the order of the subcommands (each defines its job as JOB; "study report"
#: after "study", whose sub-subcommand it is)
JOB_MODULES = ("optim.cli.pip", "optim.cli.run", "optim.cli.passby", "optim.cli.case", "optim.cli.info",
               "optim.cli.study", "optim.cli.report")


def load_jobs() -> None:
    """Register the ``JOB`` of each module of :data:`JOB_MODULES`, in that order (once per process).

    Importing a job module registers nothing: the order of the subcommands does not depend on which module some
    other code imported first.
    """
    from optim.cli.registry import JOBS, register

    for name in JOB_MODULES:
        job = import_module(name).JOB
        if job.name not in JOBS:
            register(job)


class _VersionAction(argparse.Action):
    """--version that looks the version up only when asked (keeps the import of this module light)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        from optim.about import version

        print(f"tunnelvib {version()}")
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``tunnelvib``: one subcommand per registered job (:mod:`optim.cli.registry`), the
    built-in ones loaded first (:func:`load_jobs`)."""
    from optim.cli.registry import ALIASES, JOBS

    load_jobs()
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

    0 success; 1 invalid parameters (reported by the library), a full disk, or a study some of whose points
    failed (named on stderr); 2 bad command line, an invalid case (file)
    (:class:`optim.cases.CaseError`), a malformed input file such as a study file (:class:`optim.outputs.InputError`)
    or an output folder that cannot be written; 130 interrupted (Ctrl-C: finished chunks stay cached, the same
    command resumes). A ``ValueError`` with an ``exit_code`` attribute exits with that code.
    """
    from optim.cli import kernels
    from optim.cli.registry import get_job, join_subcommand
    from optim.outputs import OutputDirError, prepare_out_dir, show_warning

    parser = build_parser()
    args = parser.parse_args(join_subcommand(sys.argv[1:] if argv is None else list(argv)))
    job = get_job(args._job)
    try:
        out = prepare_out_dir(args.out) if job.writes_files else None
        config = job.config_from_args(args)
        kernels.compile_notice(job.kernels, sys.stderr)
        with warnings.catch_warnings():  # restores the default display when the job returns (tests call main)
            warnings.showwarning = show_warning
            result = job.run(config, out, fresh=bool(getattr(args, "fresh", False)), log=sys.stderr)
    except OutputDirError as exc:
        print(f"tunnelvib {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"\ntunnelvib {args.command}: interrupted; run the same command again to resume", file=sys.stderr)
        return 130
    except ValueError as exc:  # invalid parameters reported by the library: a message, not a traceback
        print(f"tunnelvib {args.command}: error: {exc}", file=sys.stderr)
        return getattr(exc, "exit_code", 1)  # CaseError, InputError (a malformed case or study file): 2
    except OSError as exc:  # a full disk is the user's to fix, not a bug: a message; any other OSError a traceback
        if exc.errno not in (errno.ENOSPC, errno.EDQUOT):
            raise
        print(f"tunnelvib {args.command}: error: the disk is full ({exc}): free some space or choose another "
              "output folder; the stages already cached are kept, and the same command resumes from them", file=sys.stderr)
        return 1
    print(result.summary)
    if result.exit_code:  # finished, not fully successful (e.g. a study with failed points): the summary says why
        print(f"tunnelvib {args.command}: error: {result.extra.get('error', 'the job did not fully succeed')}",
              file=sys.stderr)
    return result.exit_code
