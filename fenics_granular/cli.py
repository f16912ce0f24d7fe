"""Command line: ``python3 -m fenics_granular SUBCOMMAND --help``.

Each subcommand lives in its own module with `add_arguments(parser)` and `run(args)`; module
top levels import only numpy and the standard library, so a material-point or slope run never
loads dolfinx or gmsh.
"""
import argparse
import importlib
import shlex
import sys

from .errors import ParameterError
from .scenes.schema import Key, Rule, between, check_option, ge, gt

_ANGLE = Key("number", rule=between(0, 90), unit="degrees")
_POSITIVE = Key("number", rule=gt(0))
# the context-free ranges of the command-line options: subcommand -> {dest: (flag, Key)}; scene
# keys that a flag overrides are checked again by the scene's schema (e.g. --mesh-size against
# the sample's size)
OPTIONS = {
    "triaxial": {"rate": ("--rate", Key("number", rule=gt(0), unit="1/s")),
                 "rates": ("--rates", Key("numbers", rule=gt(0), unit="1/s")),
                 "steps": ("--steps", Key("integer", rule=ge(1)))},
    "slope": {"angle": ("--angle", _ANGLE), "angles": ("--angles", Key("numbers", rule=between(0, 90), unit="degrees")),
              "fig12_angle": ("--fig12-angle", _ANGLE), "mu_l": ("--mu-l", _POSITIVE), "mu_u": ("--mu-u", _POSITIVE),
              "rate_star": ("--rate-star", _POSITIVE), "beta_star": ("--beta-star", Key("number", rule=ge(0))),
              "eps_star": ("--eps-star", _POSITIVE)},
    "study": {"ranks": ("--np", Key("integer", rule=between(1, 64, (True, True)))),
              "mesh_size": ("--mesh-size", Key("number", rule=between(0, 40, (False, True)), unit="mm")),
              "levels": ("--levels", Key("numbers", rule=between(0, 40, (False, True)), unit="mm"))},
    "bench": {"mesh_size": ("--mesh-size", Key("number", rule=between(0, 40, (False, True)),
                                                unit="mm, at most half the bench sample's 80 mm width")),
              "steps": ("--steps", Key("integer", rule=ge(1))),
              "strain": ("--strain", Key("number", rule=between(0, 50), unit="percent")),
              "degree": ("--degree", Key("integer", choices=(1, 2))),
              "petsc": ("--petsc", Key("string", rule=Rule(lambda v: shlex.split(v) is not None, "of PETSc options in shell quoting (balanced quotes)")))},
}

SUBCOMMANDS = {
    "triaxial": "fenics_granular.scenes.triaxial.cli",
    "plane-strain": "fenics_granular.scenes.plane_strain.cli",
    "slope": "fenics_granular.scenes.slope.cli",
    "calibrate": "fenics_granular.scenes.calibration.cli",
    "study": "fenics_granular.studies",
    "bench": "fenics_granular.bench",
}


def build_parser():
    parser = argparse.ArgumentParser(
        prog="python3 -m fenics_granular",
        description="Rate-dependent dilative plasticity for granular media (Andrade et al.). "
                    "Units: SI unless an option says mm or kPa.")
    sub = parser.add_subparsers(dest="command", metavar="SUBCOMMAND", required=True)
    for name, module in SUBCOMMANDS.items():
        mod = importlib.import_module(module)
        doc = (mod.__doc__ or name).strip()
        p = sub.add_parser(name, help=doc.splitlines()[0], description=doc,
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


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        check_options(args)
        return args.func(args) or 0
    except ParameterError as exc:
        if _rank() == 0:
            print(f"fenics_granular {args.command}: error: {exc}", file=sys.stderr, flush=True)
        return 2
