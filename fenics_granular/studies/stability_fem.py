"""Finite-element cases of the stability matrix: the plane-strain scene on a coarse mesh with
stiff, near-incompressible, extreme-rate, huge-step and unconfined variants."""
from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import numpy as np

import dolfinx  # noqa: F401  (ImportError here means: no FE cases on this machine)

from ..material.evolution import plane_strain_sin_phi
from ..scenes.plane_strain.setup import PlaneStrainSetup
from .cases import Outcome
from .runs import run_plane_strain, scene_variant

H_MM = 16.0
# how a run that ends in a named stepping error reports (studies.runs: exit status 3, its error
# line)
STEPPING = r"^exit 3: fenics_granular plane-strain: error: "


class RunFailed(RuntimeError):
    """A plane-strain run ended without its summary; the message is the run's own error."""


def _case(tag, *, mesh_size=H_MM, steps=17, ranks=1, material=None, loading=None, model=None,
          solver=None):
    def case():
        folder = Path(tempfile.mkdtemp(prefix=f"fg_stab_{tag}_"))
        tables = {"loading": {"steps": steps, **(loading or {})}}
        if material:
            tables["material"] = material
        if solver:
            tables["solver"] = solver
        scene = scene_variant(folder / "scene.toml", **tables)
        res = run_plane_strain(folder / "run", scene=scene, mesh_size=mesh_size, model=model,
                               ranks=ranks, reuse=False, timeout=1800)
        try:
            if not res["ok"]:
                raise RunFailed(res["reason"])
            return _outcome(res, PlaneStrainSetup.from_scene(scene, model).material)
        finally:
            shutil.rmtree(folder, ignore_errors=True)
    return case


def _outcome(res, mat):
    """Checks that can fail: stage 1 is in equilibrium (the platen reaction gives σa/σr = 2
    before loading, to 1e-8), and every step's σ1/σ3 is finite, >= 1 and below the
    plane-strain limit of the largest friction any point can reach."""
    s, h = res["summary"], res["history"]
    newton = np.asarray(h["newton_iterations"][1:], float)
    ratio = np.asarray(h["sigma1_sigma3"], float)
    start = abs(ratio[0] / 2.0 - 1.0)
    beta_max = mat.beta_law.beta_max
    mu_max = beta_max + (mat.mu_l if mat.model == "rate-independent" else mat.mu_u)
    sin_phi = float(plane_strain_sin_phi(mu_max, beta_max))
    bound = (1 + sin_phi) / (1 - sin_phi) if sin_phi < 1 else 1e3
    ok = start < 1e-8 and bool(np.all((ratio >= 1 - 1e-9) & (ratio <= bound)))
    check = (f"s1/s3 = 2 at the start to {start:.1e}; all steps in [1, {bound:.3g}] "
             f"(peak {ratio.max():.3f}, end {ratio[-1]:.3f})")
    arrays = tuple(h[c] for c in ("axial_stress", "sigma1_sigma3", "stress_ratio"))
    return Outcome(newton, check, ok, arrays, cutbacks=int(s.get("cut_backs", 0)))


def fem_cases(quick=False):
    # E/|p| >~ 1e4 (stiff, or weakly confined) leaves Newton a convergence radius of the order of
    # the elastic strain, ~1e-6: these cases are allowed 14 step halvings instead of 8
    deep = {"max_cuts": 14}
    cases = [
        ("FE: reference scene (16 mm)", _case("ref")),
        ("FE: stiff E = 40 GPa (max_cuts 14)", _case("stiff", material={"E": 40e9}, solver=deep)),
        ("FE: nu = 0.499 (P2)", _case("nu499", material={"nu": 0.499})),
        ("FE: one step of 1 % axial strain",
         _case("big1", steps=1, loading={"axial_strain": 0.01})),
        ("FE: one step of 5 % axial strain",
         _case("big5", steps=1, loading={"axial_strain": 0.05})),
        ("FE: physical time scale, rate ~ 4e-6 /s (max_cuts 14)",
         _case("phys", loading={"time_scale": "physical"}, solver=deep)),
        ("FE: confinement 1 kPa (max_cuts 14)",
         _case("soft", loading={"sigma_r_kPa": -1.0, "sigma_a_kPa": -2.0}, solver=deep)),
        ("FE: confinement 10 MPa (E = 4 GPa)",
         _case("strong", material={"E": 4e9}, loading={"sigma_r_kPa": -1e4, "sigma_a_kPa": -2e4})),
        ("FE: no-dilatancy, E = 40 GPa (max_cuts 14)",
         _case("nd", material={"E": 40e9}, model="no-dilatancy", solver=deep)),
    ]
    out = [(name, "finite element", fn, None) for name, fn in (cases[:3] if quick else cases)]
    # documented limit: the regularized rate-independent band with E/p ~ 4e5 snaps back at
    # localization; Newton's radius (~ the elastic strain) falls below the 2^-14 step floor, and
    # lateral control then only crawls until the lateral step budget stops it
    out.append(("FE: rate-independent (regularized), E = 40 GPa (max_cuts 14)", "finite element",
                _case("ri", material={"E": 40e9}, model="rate-independent", solver=deep),
                (RunFailed, STEPPING
                 + r"\d+ steps under lateral control by eps_a = .* max_steps_factor",
                 "named stepping error after the snap-back at localization: lateral control crawls "
                 "(E/p ~ 4e5) until max_steps_factor stops it")))
    out.append(("FE: unconfined (lateral stress 0)", "finite element",
                _case("free", loading={"sigma_r_kPa": -1e-9, "sigma_a_kPa": -2e-9}),
                (RunFailed, STEPPING + r"load step at t = \S+ did not converge",
                 "named stepping error: a cohesionless sample has no strength unconfined (the apex "
                 "return leaves the displacement undetermined; where Newton gives up is "
                 "round-off)")))
    return out
