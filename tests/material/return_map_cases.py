"""Inputs of the return-map regression fixture and the script that records its outputs.

`PYTHONPATH=. python3 tests/material/return_map_cases.py` writes return_map_fixture.npz with
the return map importable at the time.  The committed file was written by the straightforward
(unblocked, gather/scatter) return map of commit 2998208, before the speed work of issue 12,
with Debian 12's numpy 1.24.
"""
from pathlib import Path

import numpy as np

from fenics_granular.bench_material import cone_points
from fenics_granular.material import GranularLaw, LawState, Material, PeakDilatancy, TableDilatancy
from fenics_granular.material import return_map

FIXTURE = Path(__file__).with_name("return_map_fixture.npz")
POINTS = 1200
FIELDS = ("stress", "tangent", "eps_s", "eps_v", "rate", "mu_bar", "beta", "regime", "iterations")
BASE = Material(E=40e6, nu=0.2, mu_l=1.15, mu_u=1.5, rate_star=1.0,
                dilatancy=PeakDilatancy(0.27, 0.02))
TABLE = TableDilatancy.from_psi([0.0, 0.02, 0.05, 0.1, 0.3], [0.0, 12.0, 16.0, 6.0, 0.0])
MATERIALS = {
    "rate-dependent": BASE,
    "rate-independent": BASE.with_model("rate-independent"),
    "no-dilatancy": BASE.with_model("no-dilatancy"),
    "table": Material(E=20e6, nu=0.3, mu_l=0.9, mu_u=1.6, rate_star=0.0085, dilatancy=TABLE),
}
# (name, material, ncomp, dt, warm start from a random Δλ, maxiter); then the bench's all-cone
# points and a maxiter at which some points do not converge
CASES = [(f"{m}-{nc}{'-guess' if g else ''}", m, nc, dt, g, 30)
         for m in MATERIALS for nc in (4, 6) for dt, g in ((0.05, False), (2e-3, True))]
CASES += [(f"all-cone-{nc}", "rate-dependent", nc, 0.01, False, 30) for nc in (4, 6)]
CASES += [("rate-dependent-6-maxiter-3", "rate-dependent", 6, 0.05, False, 3)]


def inputs(ncomp, seed, n=POINTS):
    """A confined random history, increments of three sizes: elastic, cone and apex points."""
    rng = np.random.default_rng(seed)
    s0 = np.r_[[-1e5] * 3, [0.0] * (ncomp - 3)]
    st = LawState.initial(n, ncomp, GranularLaw.history, stress=s0 + rng.normal(0, 2e4, (n, ncomp)))
    st.strain[:] = rng.normal(0, 1e-3, (n, ncomp))
    st.eps_s[:] = rng.uniform(0.0, 0.15, n)
    st.eps_v[:] = rng.uniform(0.0, 0.01, n)
    st.rate[:] = np.where(rng.random(n) < 0.5, rng.uniform(0, 0.5, n), 0.0)
    scale = rng.choice([2e-5, 2e-3, 2e-2], size=(n, 1))
    tension = np.where(rng.random((n, 1)) < 0.15, 0.02, 0.0) * (np.arange(ncomp) < 3)
    strain = st.strain + rng.normal(0, 1, (n, ncomp)) * scale + tension
    return st, strain, rng.uniform(0.0, 1e-3, n)


def case(index):
    """(law, state, strain, dt, keywords of return_map) of CASES[index]."""
    name, model, ncomp, dt, guess, maxiter = CASES[index]
    if name.startswith("all-cone"):
        st, strain = cone_points(POINTS, ncomp, seed=index)
        return MATERIALS[model].law, st, strain, dt, {"maxiter": maxiter}
    st, strain, warm = inputs(ncomp, seed=100 + index)
    return (MATERIALS[model].law, st, strain, dt,
            {"guess": warm if guess else None, "maxiter": maxiter})


def outputs(upd):
    out = {f: np.asarray(getattr(upd, f)) for f in FIELDS}
    out["residuals"] = np.asarray(upd.residuals)
    out["failed"] = np.asarray(upd.failed)
    return out


def record(path=FIXTURE):
    data = {}
    for k, (name, *_rest) in enumerate(CASES):
        mat, st, strain, dt, keywords = case(k)
        for f, v in outputs(return_map(mat, st, strain, dt, **keywords)).items():
            data[f"{name}/{f}"] = v
    np.savez_compressed(path, **data)


if __name__ == "__main__":
    record()
    print(f"wrote {FIXTURE} ({FIXTURE.stat().st_size / 1e6:.2f} MB)")
