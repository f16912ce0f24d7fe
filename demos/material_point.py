# ---
# jupyter:
#   jupytext:
#     text_representation:
#       format_name: percent
# ---

# %% [markdown]
# # The law at a material point
#
# The granular model of the paper (§2): yield F = q + μp, plastic potential Q = q + βp,
# μ = β(εs) + μ̄(ε̇s), with dilatancy β(εs) from Eq 2.9 and residual friction μ̄(ε̇s) from
# Eq 2.10; tension positive, p = tr σ/3, q = √(3/2)‖dev σ‖.  This demo uses the law the way
# the finite-element problem does — `law.evaluate(strain, state, dt)` on flat Mandel rows of
# many points at once — and then drives one point through triaxial compression.
#
# `PYTHONPATH=. python3 demos/material_point.py` from the repository's root (numpy only; under
# mpirun every rank repeats it; no path needed after `pip install .`).

# %%
import numpy as np

from fenics_granular import driver, triaxial_calibration
from fenics_granular.material import CONE


def say(*args):
    try:
        from mpi4py import MPI
        if MPI.COMM_WORLD.rank:
            return
    except ImportError:
        pass
    print(*args, flush=True)


# %% [markdown]
# ## Parameters and the law object
# `triaxial_calibration()` is the paper's §3 calibration (μ̄l = 0.9, μ̄u = 1.6, ε̇s* = 0.0085 /s,
# β* = 0.2, εs* = 0.05) with E = 20 MPa, ν = 0.25.  Its `.law` is the model variant named by
# `model` — built once, with its β(εs) and μ̄(ε̇s).  The other two variants of the paper come
# from `with_model`.

# %%
material = triaxial_calibration()
law = material.law
say(f"{type(law).__name__}: history {law.history}, variants "
    f"{[type(material.with_model(m).law).__name__ for m in ('rate-independent', 'no-dilatancy')]}")

# %% [markdown]
# ## One call, many points
# A thousand points at 25 kPa confinement receive random deviatoric strain increments over
# dt = 1 s.  The response holds the stress, the new history and, built on first access, the
# consistent tangent dσ/dε — not symmetric, since the flow is non-associative (β ≠ μ).

# %%
rng = np.random.default_rng(0)
n, dt = 1000, 1.0
state = law.initial_state(n, 6, stress=[-25e3, -25e3, -25e3, 0.0, 0.0, 0.0])
strain = rng.normal(0.0, 2e-3, (n, 6))
strain[:, :3] -= strain[:, :3].mean(axis=1, keepdims=True)
response = law.evaluate(strain, state, dt)
cone = response.regime == CONE
say(f"{cone.sum()} of {n} points on the cone; max local Newton iterations "
    f"{response.iterations.max()}; tangent asymmetry "
    f"{np.abs(response.tangent - response.tangent.transpose(0, 2, 1)).max() / law.E:.1e} E")

# %% [markdown]
# The tangent is the derivative of the returned stress: a central difference in one strain
# component agrees with it to the accuracy of the difference.

# %%
h, j = 1e-9, 3
hi, lo = strain.copy(), strain.copy()
hi[:, j] += h
lo[:, j] -= h
fd = (law.evaluate(hi, state, dt).stress - law.evaluate(lo, state, dt).stress) / (2 * h)
say(f"finite-difference tangent column {j}: max error "
    f"{np.abs(fd - response.tangent[:, :, j]).max() / law.E:.1e} E")

# %% [markdown]
# ## Triaxial compression at three rates
# `driver.triaxial` holds both lateral stresses at −25 kPa by a small Newton on the tangent's
# free block while the axial strain rises at a constant rate.  The peak of −q/p is β* + μ̄
# near εs ≈ εs*; once dilatancy is spent the flow is isochoric, ε̇s equals the axial rate, and
# the residual stress ratio is Eq 2.10 at that rate.

# %%
for rate in (1e-4, 0.0085, 0.1):
    path = driver.triaxial(law, axial_rate=rate, axial_strain=0.5, n_steps=800)
    ratio = path["stress_ratio"]
    say(f"rate {rate:g} /s: peak -q/p {ratio.max():.4f} at eps_s "
        f"{path['eps_s'][np.argmax(ratio)]:.3f}, "
        f"residual {ratio[-1]:.4f}, Eq 2.10 {float(material.mu_bar_law(rate)[0]):.4f}")
    assert abs(ratio[-1] / float(material.mu_bar_law(rate)[0]) - 1) < 2e-3
