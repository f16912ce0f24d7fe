"""Command line: ``fenics-granular SUBCOMMAND --help`` (or ``python3 -m fenics_granular``).

Each subcommand lives in its own module with `add_arguments(parser)` and `run(args)`; module
top levels import only numpy and the standard library, so a material-point or slope run never
loads dolfinx or gmsh.  Exit statuses: `EXIT_STATUSES`.
"""
import argparse
import importlib
import logging
import os
import shlex
import sys
import textwrap

from . import __version__
from .errors import ParameterError
from .scenes.schema import Key, Rule, between, check_option, ge, gt
from .stepping import SteppingError

_ANGLE = Key("number", rule=between(0, 90), unit="degrees")
_POSITIVE = Key("number", rule=gt(0))
# the context-free ranges of the command-line options: subcommand -> {dest: (flag, Key)}; scene
# keys that a flag overrides are checked again by the scene's schema (e.g. --mesh-size against
# the sample's size)
OPTIONS = {
    "triaxial": {"rate": ("--rate", Key("number", rule=gt(0), unit="1/s")),
                 "rates": ("--rates", Key("numbers", rule=gt(0), unit="1/s")),
                 "steps": ("--steps", Key("integer", rule=ge(1)))},
    "slope": {"angle": ("--angle", _ANGLE),
              "angles": ("--angles", Key("numbers", rule=between(0, 90), unit="degrees")),
              "fig12_angle": ("--fig12-angle", _ANGLE), "mu_l": ("--mu-l", _POSITIVE),
              "mu_u": ("--mu-u", _POSITIVE), "rate_star": ("--rate-star", _POSITIVE),
              "beta_star": ("--beta-star", Key("number", rule=ge(0))),
              "eps_star": ("--eps-star", _POSITIVE)},
    "study": {"ranks": ("--np", Key("integer", rule=between(1, 64, (True, True)))),
              "mesh_size": ("--mesh-size",
                            Key("number", rule=between(0, 40, (False, True)), unit="mm")),
              "levels": ("--levels",
                         Key("numbers", rule=between(0, 40, (False, True)), unit="mm"))},
    "bench": {"mesh_size": ("--mesh-size",
                            Key("number", rule=between(0, 40, (False, True)),
                                unit="mm, at most half the bench sample's 80 mm width")),
              "steps": ("--steps", Key("integer", rule=ge(1))),
              "strain": ("--strain", Key("number", rule=between(0, 50), unit="percent")),
              "degree": ("--degree", Key("integer", choices=(1, 2))),
              "petsc": ("--petsc",
                        Key("string",
                            rule=Rule(lambda v: shlex.split(v) is not None,
                                      "of PETSc options in shell quoting (balanced quotes)")))},
}

EXIT_STATUSES = {0: "success", 1: "an unexpected error (a Python traceback: please report it)",
                 2: "bad input: a refused option, scene file, parameter or restart (one line on "
                    "stderr names it); nothing was run",
                 3: "stepping failure: a load step did not converge after the allowed cut-backs "
                    "(--restart continues from the last converged step)"}

SUBCOMMANDS = {
    "triaxial": "fenics_granular.scenes.triaxial.cli",
    "plane-strain": "fenics_granular.scenes.plane_strain.cli",
    "slope": "fenics_granular.scenes.slope.cli",
    "calibrate": "fenics_granular.scenes.calibration.cli",
    "study": "fenics_granular.studies",
    "bench": "fenics_granular.bench",
    "list-scenes": "fenics_granular.scenes.listing",
}


def program_name(argv0=None):
    """How the user ran us: ``fenics-granular`` (the installed script), ``python3 -m
    fenics_granular`` (the package's __main__) or the script's own name."""
    name = os.path.basename(argv0 if argv0 is not None else (sys.argv[0] if sys.argv else ""))
    if name in ("", "__main__.py", "-c"):
        return "python3 -m fenics_granular"
    return name


def summary(doc):
    """The one-line summary of a module docstring: its first paragraph, lines joined."""
    return " ".join(doc.strip().split("\n\n")[0].split())


def exit_statuses():
    """The --help epilog: every exit status and what it means."""
    return "exit status:\n" + "\n".join(
        textwrap.fill(f"{k}  {v}", 90, initial_indent="  ", subsequent_indent="     ")
        for k, v in EXIT_STATUSES.items())


def build_parser(prog=None):
    parser = argparse.ArgumentParser(
        prog=prog or program_name(),
        description="Rate-dependent dilative plasticity for granular media (Andrade et al.). "
                    "Units: SI unless an option says mm or kPa.",
        epilog=exit_statuses(), formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="SUBCOMMAND", required=True)
    for name, module in SUBCOMMANDS.items():
        mod = importlib.import_module(module)
        doc = (mod.__doc__ or name).strip()
        p = sub.add_parser(name, help=summary(doc), description=doc, epilog=exit_statuses(),
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        mod.add_arguments(p)
        p.set_defaults(func=mod.run)
    return parser


def check_options(args):
    """Refuse, by flag, a command-line value outside its range (`OPTIONS`), and an --out that
    is not a folder."""
    for dest, (flag, spec) in OPTIONS.get(args.command, {}).items():
        check_option(flag, getattr(args, dest, None), spec)
    out = getattr(args, "out", None)
    if out is not None and out.exists() and not out.is_dir():
        raise ParameterError(f"--out = '{out}' is not allowed; expected a folder (it is a file)")


def _rank():
    """This process's MPI rank if mpi4py is loaded, else 0 (errors print once under mpirun)."""
    mpi = sys.modules.get("mpi4py.MPI")
    return mpi.COMM_WORLD.rank if mpi is not None else 0


def main(argv=None, prog=None):
    """Run the command line `argv` (default: sys.argv[1:]); returns the exit status
    (`EXIT_STATUSES`)."""
    parser = build_parser(prog)
    args = parser.parse_args(argv)
    # dolfinx routes Python warnings into logging (logging.captureWarnings); 0.5 also gives the
    # root logger a stderr handler, 0.9 does not, and there the warnings (ResolutionWarning,
    # RegularizationWarning, ...) vanished.  The same handler on both (a no-op if one exists).
    logging.basicConfig()
    try:
        check_options(args)
        return args.func(args) or 0
    except ParameterError as exc:
        _error(args, exc, file=sys.stderr)
        return 2
    except SteppingError as exc:
        _error(args, exc, file=sys.stdout)
        return 3


def _error(args, exc, file):
    """One line, on rank 0 only, under the package's name (scripts parse it, whatever `prog`)."""
    if _rank() == 0:
        print(f"fenics_granular {args.command}: error: {exc}", file=file, flush=True)
