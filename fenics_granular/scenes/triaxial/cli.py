"""Triaxial compression at a material point (§3, Figs 6-8): no dolfinx needed.

Writes DIR/history.csv (time, axial_strain, shear_strain, volumetric_strain, p, q,
stress_ratio = -q/p, mu_bar, beta, local_iterations, ...; tension positive, volumetric_strain
> 0 is dilation) and PNGs.  --rates overlays Fig 6a/6b, --ablation gives Fig 7, and
fig8b_local_convergence.png shows the local Newton residuals (Fig 8b).
"""
from __future__ import annotations

import json
from pathlib import Path

from ...errors import require
from ...material.params import MODELS
from ..config import load_scene
from . import figures
from .run import progress, run_one, summarize, write_history
from .schema import FLAGS, SCHEMA


def add_arguments(p):
    p.add_argument("--out", required=True, type=Path, help="output folder")
    p.add_argument("--scene", default="triaxial",
                   help="scene TOML (default: the paper's §3 set-up)")
    p.add_argument("--model", choices=MODELS, help="override the scene's model")
    p.add_argument("--rate", type=float, help="axial strain rate [1/s] (default from the scene)")
    p.add_argument("--rates", nargs="*", type=float, metavar="R",
                   help="run several rates [1/s] and overlay Fig 6a/6b (no values: the scene's "
                        "list)")
    p.add_argument("--ablation", action="store_true",
                   help="Fig 7: full model vs no dilatancy vs no rate effect at --rate")
    p.add_argument("--steps", type=int, help="load steps (default from the scene)")


def run(args):
    overrides = {FLAGS[f]: (f, v) for f, v in (("--rate", args.rate), ("--steps", args.steps))
                 if v is not None}
    scene, mat = load_scene(args.scene, SCHEMA, args.model, overrides)
    loading = scene["loading"]
    rates = None if args.rates is None else (args.rates or scene["figures"]["rates"])
    require("--rates", args.rates, rates is None or len(rates) > 0,
            f"rates [1/s] (none given, and {scene['_path']} has no [figures] rates)")
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    summary = {}
    if rates is not None:
        runs = {}
        for r in rates:
            runs[r] = run_one(mat, {**loading, "axial_rate": r})
            write_history(runs[r], out / f"rate_{r:g}")
            progress(f"rate {r:g}/s", runs[r], mat)
        figures.fig_rates(runs, mat, out)
        summary["rates"] = {f"{r:g}": summarize(h, mat, r) for r, h in runs.items()}
    if args.ablation:
        runs = {m: run_one(mat.with_model(m), loading) for m in MODELS}
        for m, h in runs.items():
            write_history(h, out / m)
            progress(m, h, mat.with_model(m))
        figures.fig_ablation(runs, mat, loading["axial_rate"], out)
        summary["ablation"] = {m: summarize(h, mat.with_model(m), loading["axial_rate"])
                               for m, h in runs.items()}
    h = run_one(mat, loading)
    write_history(h, out)
    progress(f"{mat.model} at {loading['axial_rate']:g}/s", h, mat)
    figures.fig_single(h, out)
    figures.fig_local_convergence(h, out)
    summary["run"] = summarize(h, mat, loading["axial_rate"])
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(f"wrote {out}/history.csv, summary.json and PNGs")
