"""Granular paths of the material-point driver and the script that records their histories.

`PYTHONPATH=. python3 tests/material/driver_cases.py` writes driver_fixture.npz with the
driver importable at the time.  The committed file was written by the driver of commit
9a4f6b3, which called the return map itself (before it ran any `Law` through `evaluate`).
"""
from pathlib import Path

import numpy as np

from fenics_granular.material import Material, TableDilatancy, driver, triaxial_calibration

FIXTURE = Path(__file__).with_name("driver_fixture.npz")
TABLE = Material(E=20e6, nu=0.3, mu_l=0.9, mu_u=1.6, rate_star=0.0085,
                 dilatancy=TableDilatancy.from_psi([0.0, 0.02, 0.05, 0.1, 0.3],
                                                   [0.0, 12.0, 16.0, 6.0, 0.0]))


def paths():
    """(name, history) of triaxial and plane-strain paths of the three models and a table."""
    base = triaxial_calibration()
    for model in ("rate-dependent", "rate-independent", "no-dilatancy"):
        law = base.with_model(model).law
        yield f"triaxial-{model}", driver.triaxial(law, axial_rate=0.002, axial_strain=0.3,
                                                   n_steps=150)
        yield f"plane_strain-{model}", driver.plane_strain(law, n_steps=100)
    yield "plane_strain-table", driver.plane_strain(TABLE.law, axial_strain=0.2, n_steps=120)
    yield "triaxial-table", driver.triaxial(TABLE.law, axial_strain=0.3, n_steps=100)


def arrays(name, history):
    """The history as named arrays (the local residuals flattened, with their counts)."""
    data = {f"{name}/keys": np.array(list(history))}
    for k, v in history.items():
        if k == "local_residuals":
            data[f"{name}/residual_counts"] = np.array([len(r) for r in v])
            data[f"{name}/residuals"] = np.concatenate([np.asarray(r, float) for r in v])
        else:
            data[f"{name}/{k}"] = np.asarray(v)
    return data


def record(path=FIXTURE):
    data = {}
    for name, history in paths():
        data.update(arrays(name, history))
    np.savez_compressed(path, **data)


if __name__ == "__main__":
    record()
    print(f"wrote {FIXTURE} ({FIXTURE.stat().st_size / 1e6:.2f} MB)")
