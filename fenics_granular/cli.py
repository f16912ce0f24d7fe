"""Command line: ``python3 -m fenics_granular SUBCOMMAND --help``.

Each subcommand lives in its own module with `add_arguments(parser)` and `run(args)`; module
top levels import only numpy and the standard library, so a material-point or slope run never
loads dolfinx or gmsh.
"""
import argparse
import importlib
import sys

from .errors import ParameterError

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


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args) or 0
    except ParameterError as exc:
        print(f"fenics_granular {args.command}: error: {exc}", file=sys.stderr)
        return 2
