"""Granular flow down an infinite slope (§4.1, Figs 10-12): a 1D layer, numpy only (no dolfinx).

Momentum balance (Eq 4.1) over the depth of an infinite layer: no-slip base, traction-free
surface, starting at rest in the solid-like (rigid) state.  μ is read as the stress ratio τ/σn
of the paper's Eq 4.2: a flowing cell carries τ = σn μ(εs, ε̇s) with μ = β(εs) + μ̄(ε̇s)
(Eq 2.11, 2.9, 2.10), ε̇s = |∂v/∂z| (no 1/√3: that factor belongs to the §2 invariants, not used
here) and εs the accumulated ε̇s; steady flow needs μ̄(ε̇s) = tan θ, so a steady profile is linear
with ε̇s = Eq 2.10 inverted at tan θ.  Schemes and their time-step bounds: scenes/slope/solver.py.
Calibration (§4.1 is ambiguous; reasons in slope.toml): μ̄l = tan 19°, μ̄u = tan 25° (the text's
second "μ̄l"), β* = tan 3°, ε̇s* = 3.5 /s (the printed "ε̇s* = 3.5" read as the Eq 2.10 rate) and
εs* = 0.5 (not given).  Then: no flow below 19°, flow that arrests up to 21.6° (tan θ < μ̄l + β*),
steady flow from 21.6° to 25°, unbounded acceleration above.

Writes DIR/profiles.csv (time, z, velocity at the profile stations), DIR/surface.csv (time,
surface_velocity), DIR/summary.json and slope.png; with --angles or --figures one folder
DIR/theta_<angle>/ per angle plus fig10_profiles.png, fig11_surface_velocity.png and (with
--figures) fig12_models.png.  Units: SI, angles in degrees.
"""
from __future__ import annotations

import json
from pathlib import Path

from ...errors import ParameterError
from ...material.params import MODELS
from .run import run_case
from .setup import FLAGS, choose_dt, configure, make_scheme
from .solver import SCHEMES


def add_arguments(p):
    p.add_argument("--out", required=True, type=Path, help="output folder")
    p.add_argument("--angle", type=float, help="inclination θ [degrees]")
    p.add_argument("--angles", nargs="+", type=float, metavar="DEG",
                   help="several inclinations (Figs 10, 11)")
    p.add_argument("--figures", action="store_true",
                   help="Figs 10-12: the scene's angles (unless --angles) and the three models at "
                        "fig12_angle")
    p.add_argument("--fig12-angle", type=float, help="inclination of Fig 12 [degrees] (default 22)")
    p.add_argument("--model", choices=MODELS, help="override the scene's model")
    p.add_argument("--scheme", choices=sorted(SCHEMES), help="implicit (default) or paper (Eq 4.2)")
    p.add_argument("--scene", default="slope", help="scene TOML (default: slope.toml, documented)")
    for flag, (_, _, text) in FLAGS.items():
        p.add_argument("--" + flag.replace("_", "-"), type=int if flag == "n_z" else float,
                       help=text)


def run(args):
    from . import figures as figs

    mat, layer_table, run_table, figures = configure(args)
    angles = args.angles or (figures["angles"] if args.figures else None)
    if angles is None and args.angle is None:
        raise ParameterError("angle = None is not allowed; expected --angle DEG, --angles DEG... "
                             "or --figures")
    cases = [(mat, a) for a in angles or [args.angle]]
    cases += [(mat.with_model(m), figures["fig12_angle"]) for m in MODELS] if args.figures else []
    for m, a in cases:                            # the step bound of every case, before any output
        choose_dt(make_scheme(m, layer_table, a, run_table["scheme"]), run_table)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    if angles is None:
        res, summary = run_case(mat, layer_table, run_table, args.angle, out)
        figs.single(res, summary, out / "slope.png")
        print(f"wrote {out}/profiles.csv, surface.csv, summary.json, slope.png")
        return 0
    runs = {a: run_case(mat, layer_table, run_table, a, out / f"theta_{a:g}") for a in angles}
    figs.fig10(runs, out / "fig10_profiles.png")
    figs.fig11(runs, mat, out / "fig11_surface_velocity.png")
    everything = {"angles": {f"{a:g}": s for a, (_, s) in runs.items()}}
    if args.figures:
        a12 = figures["fig12_angle"]
        models = {m: run_case(mat.with_model(m), layer_table, run_table, a12,
                              out / f"fig12_theta_{a12:g}" / m, t_end=figures["fig12_t_end"])
                  for m in MODELS}
        figs.fig12(models, a12, out / "fig12_models.png")
        everything["fig12"] = {m: s for m, (_, s) in models.items()}
    (out / "summary.json").write_text(json.dumps(everything, indent=2))
    print(f"wrote {out}/summary.json, theta_*/ and figures")
    return 0
