"""Plane-strain compression with shear banding (§4.2, Figs 13-17); MPI-parallel (dolfinx).

Writes to DIR: history.csv (one row per converged step, flushed), newton.csv (step,
iteration, residual_norm of every Newton iteration of the accepted steps), summary.json,
XDMF + h5 per field (displacement, eps_s, shear_strain_rate, mu_bar, beta, q, p; DG0 cell
averages), fig14_mu_bar_band.png, fig16_shear_strain.png, fig17_q.png, and checkpoint/ for
--restart.  --compare adds the three models and a second mesh in sub-folders,
fig15_stress_ratio.png, fig16_eps_s_models.png and fig17_q_models.png.  Ratios: sigma1_sigma3 =
σa/σr (platen reaction over applied lateral stress), stress_ratio = −q/p of the sample-average
stress.  PETSc options go after `--`:
    mpirun -n 2 python3 demos/plane_strain.py --out out/ps -- -pc_type gamg -ksp_type gmres
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from ...block_solver_names import NAMES as LINEAR_SOLVERS
from ...errors import ParameterError
from ...material.params import MODELS
from ...stepping import SteppingError
from ..listing import scenes_of
from . import restart as restarts
from .setup import PlaneStrainSetup

PRINTED = ("model", "band_angle_at_onset_deg", "band_angle_at_onset_ridge_deg",
           "acoustic_band_angle_deg",
           "band_angle_at_localization_deg", "acoustic_band_angle_at_localization_deg",
           "band_angle_deg", "band_dominant_share", "band_dominant_chord_fraction",
           "localization_axial_strain", "acoustic_onset_axial_strain", "peak_sigma1_sigma3",
           "residual_sigma1_sigma3", "mu_bar_in_band_final", "mu_bar_out_band_final",
           "mean_newton_iterations", "cut_backs", "dofs", "ranks", "wall_time_s",
           "peak_memory_per_rank_MB")   # summary keys printed at the end


def add_arguments(p):
    p.add_argument("--out", required=True, type=Path, help="output folder")
    p.add_argument("--scene", default="plane_strain",
                   help="a scene TOML file, or the name of a packaged one: "
                        f"{', '.join(scenes_of('plane-strain'))} (default: plane_strain, "
                        "80 x 140 mm; `list-scenes` says what each is)")
    p.add_argument("--mesh-size", type=float, metavar="MM",
                   help="element size in mm (default: the scene's)")
    p.add_argument("--model", choices=MODELS, help="override the scene's model")
    p.add_argument("--restart", action="store_true",
                   help="continue from DIR/checkpoint (any rank count); refused if there is none")
    p.add_argument("--steps", type=int, help="nominal load steps (default: the scene's)")
    p.add_argument("--regularization-eta", type=float, metavar="ETA",
                   help="viscosity of the rate-independent runs, mu_bar = mu_l + ETA * rate "
                        "(default: the scene's [solver] regularization_eta; 0 = plain model)")
    p.add_argument("--linear-solver", choices=LINEAR_SOLVERS, metavar="NAME",
                   help="solver of the [u, eps_bar] tangent of a scene with [gradient], of "
                        f"{', '.join(LINEAR_SOLVERS)} (default: the scene's [solver] "
                        "linear_solver, mumps; docs/benchmarks.md says which when)")
    p.add_argument("--compare", action="store_true",
                   help="Figs 15-17: run all three models, the rate-dependent and rate-independent "
                        "ones also at --fine-mesh, and the rate-independent one at twice its "
                        "regularization")
    p.add_argument("--fine-mesh", type=float, metavar="MM",
                   help="second mesh for --compare (default h/2)")
    p.add_argument("--quiet", action="store_true", help="no per-step progress lines")
    p.add_argument("petsc", nargs=argparse.REMAINDER, help="PETSc options after `--`")


def setup_from_args(args, model, mesh_size_mm, mesh_flag="--mesh-size"):
    """The scene's setup for `model` and `mesh_size_mm` (None: the scene's; refused by the name
    `mesh_flag`), with --steps, --regularization-eta and --linear-solver over the scene's
    values."""
    flags = {mesh_flag: mesh_size_mm, "--steps": args.steps,
             "--regularization-eta": args.regularization_eta,
             "--linear-solver": args.linear_solver}
    return PlaneStrainSetup.from_scene(args.scene, model, flags=flags)


def petsc_tokens(argv):
    """The PETSc options after `--`, refused when a value follows no -option."""
    tokens = [a for a in argv if a != "--"]
    if tokens and not tokens[0].startswith("-"):
        raise ParameterError(f"PETSc option value {tokens[0]!r} is not allowed; expected -option "
                             "[value] pairs after `--`, e.g. -- -ksp_type gmres")
    return tokens


def run(args):
    tokens = petsc_tokens(args.petsc)
    if args.restart:
        restarts.require_checkpoint(args.out, args.compare)
    make = (lambda model, mm, flag: setup_from_args(args, model, mm, flag))
    plan = None if args.compare else setup_from_args(args, args.model, args.mesh_size)
    from ...fem.petsc_options import options_from_argv
    from .compare import compare_runs
    from .report import against_experiment, json_default
    from .run import run_scene, world

    petsc = options_from_argv(tokens)
    comm = world()
    try:
        if args.compare:
            compare_runs(args, comm, petsc, make)
            return 0
        summary = run_scene(plan, args.out, comm, args.restart, petsc, args.quiet)
    except SteppingError as exc:
        if comm.rank == 0:
            print(f"fenics_granular plane-strain: error: {exc}", flush=True)
        return 3
    if comm.rank == 0:
        print(json.dumps({k: summary[k] for k in PRINTED}, indent=1, default=json_default))
        print("\n".join(against_experiment(summary)), flush=True)
    return 0
