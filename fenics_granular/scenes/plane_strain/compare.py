"""`plane-strain --compare` (Fig 15): the three models on the scene's mesh, the rate-dependent
and rate-independent ones also on a finer mesh, the latter also at twice its regularization; each in
its own sub-folder of --out, then fig15_stress_ratio.png, fig16_eps_s_models.png,
fig17_q_models.png (both models at the end on the fine mesh, one colour scale) and compare.json.
"""
from __future__ import annotations

import json

import numpy as np

from ...errors import ParameterError
from ...material.params import MODELS
from . import restart
from .report import json_default
from .run import run_scene


def compare_runs(args, comm, petsc, make_setup):
    """Run (or, with --restart, reuse: its checkpoint must be of the same run) every comparison
    run; returns {folder name: summary}.
    `make_setup(model, mesh_mm, flag)` gives the setup with the command line's overrides; every
    run's setup is built (and so checked) before the first one starts."""
    from . import figures as figs

    plan = comparison_setups(args, make_setup)
    summaries = {}
    for name, (_, setup) in plan.items():
        folder = args.out / name
        if args.restart and (folder / "summary.json").exists() and restart.check(setup, folder):
            summaries[name] = json.loads((folder / "summary.json").read_text())
        else:
            summaries[name] = run_scene(setup, folder, comm, args.restart, petsc, args.quiet)
    if comm.rank == 0:
        base = next(iter(plan.values()))[1]
        figs.fig15([(label, args.out / name / "history.csv") for name, (label, _) in plan.items()],
                   args.out / "fig15_stress_ratio.png")
        eps_s, q = _end_panels(args.out, fine_mesh_mm(args, base))
        figs.models_side_by_side(eps_s, args.out / "fig16_eps_s_models.png", r"$\epsilon_s$",
                                 r"Fig 16: accumulated plastic shear strain $\epsilon_s$ at the "
                                 r"end")
        figs.models_side_by_side(q, args.out / "fig17_q_models.png", "q [kPa]",
                                 "Fig 17: deviatoric stress q at the end")
        (args.out / "compare.json").write_text(json.dumps(summaries, indent=1,
                                                          default=json_default))
    return summaries


def comparison_setups(args, make_setup):
    """{folder name: (label, setup)} of every comparison run, in order."""
    base = make_setup(None, args.mesh_size, "--mesh-size")
    if base.mesh_file:
        raise ParameterError("--compare is not allowed with a [sample] mesh_file "
                             f"({base.scene_path}); expected a scene meshed in memory (the "
                             "comparison adds a mesh of half the size)")
    h_mm, fine = 1e3 * base.h, fine_mesh_mm(args, base)
    eta = float(base.solver["regularization_eta"])
    plan = {}
    for model, mm, eta_run in planned_runs(h_mm, fine, eta):
        setup = make_setup(model, mm, "--fine-mesh" if mm != h_mm else "--mesh-size")
        if eta_run is not None:
            setup = setup.with_regularization(eta_run)
        name = f"{model}_h{mm:g}" + (f"_eta{eta_run:g}" if eta_run else "")
        label = f"{model}, h = {mm:g} mm" + (
            f", eta = {eta_run:g}" if eta_run else
            (f", eta = {eta:g}" if model == "rate-independent" and eta else ""))
        plan[name] = (label, setup)
    return plan


def fine_mesh_mm(args, base):
    """The comparison's second mesh size [mm]: --fine-mesh, or half the scene's."""
    return args.fine_mesh if args.fine_mesh is not None else 0.5e3 * base.h


def planned_runs(h_mm, fine_mm, eta):
    """[(model, mesh size [mm], regularization η or None for the scene's)] of the comparison:
    the three models on the scene's mesh, the rate-dependent and rate-independent ones also on
    the fine mesh (Figs 16 and 17 show those two), the latter at 2η too."""
    runs = [(m, h_mm, None) for m in MODELS] + [(m, fine_mm, None)
                                                for m in ("rate-dependent", "rate-independent")]
    if eta > 0:
        runs.append(("rate-independent", h_mm, 2 * eta))
    return runs


def _end_panels(out, h_mm):
    """Figs 16 and 17's panels: εs and q [kPa] at the end of the rate-dependent and
    rate-independent runs."""
    eps_s, q = [], []
    for model in ("rate-dependent", "rate-independent"):
        with np.load(out / f"{model}_h{h_mm:g}" / "contours.npz") as c:
            title = f"{model}, h = {h_mm:g} mm"
            eps_s.append((title, c["polygons"], c["eps_s"]))
            q.append((title, c["polygons"], c["q"] / 1e3))
    return eps_s, q
