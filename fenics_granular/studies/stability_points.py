"""Material-point cases of the stability matrix (no dolfinx): stiff, extreme-rate,
extreme-dilatancy, huge/tiny-step and apex cases at one Gauss point."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..material import APEX, Material, PeakDilatancy, return_map, triaxial_calibration
from ..material.driver import mixed_control, plane_strain, triaxial
from ..material.tensors import p_q
from .cases import Outcome

PS = Material(E=40e6, nu=0.2, mu_l=1.15, mu_u=1.5, rate_star=1.0,
              dilatancy=PeakDilatancy(0.27, 0.02))


def _critical_state(mat, rate=0.002, confining=25e3, strain=0.6, steps=600, tol=5e-3):
    """Triaxial run whose check is the isochoric critical state −q/p = μ̄(ε̇a) (Eq 2.10)."""
    def case():
        h = triaxial(mat.law, confining=confining, axial_rate=rate, axial_strain=strain,
                     n_steps=steps)
        want = float(mat.mu_bar_law(rate)[0])
        got = float(h["stress_ratio"][-1])
        return Outcome(h["global_iterations"],
                       f"residual -q/p {got:.5g} vs Eq 2.10 {want:.5g} (tol {tol:g})",
                       abs(got / want - 1) < tol, (h["stress"], h["eps_v"], h["mu_bar"]))
    return case


def _eps_v_limit(mat, rel=2e-3):
    def case():
        h = triaxial(mat.law, axial_rate=0.002,
                     axial_strain=1.5 if mat.dilatancy.eps_star > 0.1 else 0.6, n_steps=1500)
        d = mat.dilatancy
        want = d.beta_star * d.eps_star * math.e
        got = float(h["eps_v"][-1])
        ok = abs(got - want) <= rel * max(want, 1e-12) + 1e-14
        return Outcome(h["global_iterations"],
                       f"final plastic eps_v {got:.5g} vs beta* eps* e = {want:.5g}",
                       ok, (h["stress"], h["eps_v"]))
    return case


def _spiky_dilatancy():
    """εs* = 1e-4 < Δεs per step: β rises and dies inside one step.  Backward Euler then
    under-integrates ∫β dεs (β is evaluated at the end of the step): reported, not hidden."""
    mat = replace(triaxial_calibration(), dilatancy=PeakDilatancy(0.2, 1e-4))

    def case():
        h = triaxial(mat.law, axial_rate=0.002, axial_strain=0.3, n_steps=300)
        exact = 0.2 * 1e-4 * math.e
        ratio = float(h["stress_ratio"][-1] / mat.mu_bar_law(0.002)[0])
        return Outcome(h["global_iterations"],
                       f"finite, critical state reached ({ratio:.4f}); eps_v {h['eps_v'][-1]:.3g} "
                       f"vs exact {exact:.3g}: step >> eps* under-integrates dilation",
                       abs(ratio - 1) < 5e-3, (h["stress"], h["eps_v"]))
    return case


def _one_big_step(axial):
    """The whole axial strain in one backward-Euler step from the consolidated state."""
    def case():
        h = plane_strain(PS.law, axial_rate=1.0, axial_strain=axial, n_steps=1)
        p, q = p_q(h["stress"][-1])
        mu = float(h["beta"][-1] + h["mu_bar"][-1])
        f = abs(q + mu * p) / abs(p)
        return Outcome(h["global_iterations"],
                       f"one step of {axial:.0%}: yield residual |F|/|p| = {f:.1e}",
                       f < 1e-9, (h["stress"],))
    return case


def _tiny_step():
    def case():
        h = plane_strain(PS.law, axial_rate=1.0, axial_strain=1e-9, n_steps=1)
        d_sigma = h["stress"][-1, 1] - (-210e3)
        # elastic: Δσyy = (K + 4G/3)Δεyy + (K − 2G/3)Δεxx, with Δσxx = 0 → Δσyy = E' Δεyy
        e_ps = PS.E / (1 - PS.nu**2)
        got = d_sigma / (-1e-9)
        return Outcome(h["global_iterations"],
                       f"elastic modulus {got:.6g} vs E/(1-nu^2) = {e_ps:.6g}",
                       abs(got / e_ps - 1) < 1e-5, (h["stress"],))
    return case


def _zero_confinement():
    """Confinement 1e-30 Pa: a cohesionless cone carries no stress; under axial compression the
    point must stay at σ ≈ 0 (within the 1e-10 Pa Newton tolerance) rather than produce NaN or
    a spurious strength."""
    def case():
        h = triaxial(triaxial_calibration().law, confining=1e-30, axial_rate=0.002,
                     axial_strain=0.01, n_steps=10)
        smax = float(np.abs(h["stress"]).max())
        return Outcome(h["global_iterations"],
                       f"no strength: max |sigma| = {smax:.1e} Pa at 1 % axial strain",
                       smax <= 1e-9, (h["stress"],))
    return case


def _tensile_unloading():
    """Compress past the peak, then reverse into extension and on into tension: the point
    unloads elastically, yields in extension and ends at the apex without a NaN."""
    def case():
        mat = triaxial_calibration()
        state = mat.law.initial_state(1, 6, stress=np.array([-25e3] * 3 + [0.0] * 3))
        path = np.r_[np.linspace(-1e-3, -0.08, 80), np.linspace(-0.08, 0.05, 130)]
        ups, its = mixed_control(mat.law, state, np.zeros(6), path, 1.0, [0, 2], [-25e3, -25e3])
        # then the lateral confinement is released too: pure tension → apex
        ups2 = return_map(mat.law, state, state.strain + np.r_[1e-3, 1e-3, 1e-3, 0, 0, 0], 1.0)
        stress = np.array([u.stress[0] for u in ups])
        ok = ups2.regime[0] == APEX and np.all(ups2.stress == 0) and np.all(ups2.tangent == 0)
        return Outcome(its,
                       "extension yields, then tension returns to the apex (sigma = 0, tangent 0)",
                       bool(ok), (stress, ups2.stress, ups2.tangent))
    return case


def _apex_from_zero():
    def case():
        st = PS.law.initial_state(1000, 4)
        rng = np.random.default_rng(0)
        strain = rng.normal(0, 1e-3, (1000, 4))
        strain[:, :3] += 2e-3  # dilating from zero stress
        u = return_map(PS.law, st, strain, 1.0)
        ok = bool(np.all(u.regime == APEX) and np.all(u.stress == 0))
        return Outcome([1], "all 1000 points at the apex with sigma = 0", ok, (u.stress, u.tangent))
    return case


def material_point_cases():
    base = triaxial_calibration()
    cases = [
        ("stiff E = 40 GPa", _critical_state(replace(base, E=40e9))),
        ("nu = 0.49", _critical_state(replace(base, nu=0.49))),
        ("nu = 0.499", _critical_state(replace(base, nu=0.499))),
        ("rate 1e-12 /s", _critical_state(base, rate=1e-12)),
        ("rate 1e3 /s", _critical_state(base, rate=1e3)),
        ("rate_star 1e-12 /s", _critical_state(replace(base, rate_star=1e-12))),
        ("rate_star 1e12 /s", _critical_state(replace(base, rate_star=1e12))),
        ("mu_u = mu_l", _critical_state(replace(base, mu_u=base.mu_l))),
        ("mu_u = 2.9 >> mu_l",
         _critical_state(replace(base, mu_u=2.9), rate=0.1, strain=1.0, steps=1000)),
        ("beta_star = 0", _eps_v_limit(replace(base, dilatancy=PeakDilatancy(0.0, 0.05)))),
        ("beta_star = 0.8", _eps_v_limit(replace(base, dilatancy=PeakDilatancy(0.8, 0.05)))),
        ("eps_star = 1e-4 (beta spikes in one step)", _spiky_dilatancy()),
        ("one step of 1 % axial strain", _one_big_step(0.01)),
        ("one step of 5 % axial strain", _one_big_step(0.05)),
        ("one step of 1e-9 axial strain", _tiny_step()),
        ("tensile unloading to the apex", _tensile_unloading()),
        ("dilation from zero stress (apex)", _apex_from_zero()),
        ("confinement 1 kPa", _critical_state(base, confining=1e3)),
        # E scaled with the confinement (sand stiffens with pressure): 20 MPa at 10 MPa would
        # need 50 % elastic strain before the critical state
        ("confinement 10 MPa (E = 8 GPa)", _critical_state(replace(base, E=8e9), confining=10e6)),
        ("no-dilatancy, E = 40 GPa, rate 1e3 /s",
         _critical_state(replace(base, E=40e9, model="no-dilatancy"), rate=1e3)),
        ("no-dilatancy, rate 1e-12 /s",
         _critical_state(base.with_model("no-dilatancy"), rate=1e-12)),
        ("rate-independent, E = 40 GPa, rate 1e3 /s",
         _critical_state(replace(base, E=40e9, model="rate-independent"), rate=1e3)),
        ("rate-independent, nu = 0.499, 10 MPa",
         _critical_state(replace(base, E=8e9, nu=0.499, model="rate-independent"), confining=10e6)),
    ]
    cases.append(("zero confinement (cohesionless)", _zero_confinement()))
    return [(name, "material point", fn, None) for name, fn in cases]
