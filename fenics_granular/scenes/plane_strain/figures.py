"""Figures of the plane-strain scene (rank 0, from history.csv and gathered cell fields).

fig14_mu_bar_band.png      μ̄ inside vs outside the band against εa (paper Fig 14)
fig15_stress_ratio.png     σ1/σ3 = σa/σr against εa for several runs (paper Fig 15)
fig16_shear_strain.png     accumulated plastic shear strain εs at the end (Fig 16)
fig17_q.png                deviatoric stress q = √(3 J2) at the end (Fig 17)
fig16_eps_s_models.png     εs at the end, rate-dependent beside rate-independent (`--compare`)
fig17_q_models.png         q at the end, the same two runs on one colour scale: the paper's
                           Fig 17 compares the models' bands, not in vs out
band_evolution.png         log10 of the shear strain rate at the frames around localization, with
                           the acoustic-tensor direction drawn through the imperfection
"""
from __future__ import annotations

import numpy as np

from ... import plots
from ...tables import read_csv


def fig14(history, path, title="", localization=None):
    """μ̄ in/out of the band; the in-band curve starts when some cells pass the band criterion;
    a dotted line marks the measured localization strain."""
    h = read_csv(history) if not isinstance(history, dict) else history
    plt = plots.pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ea = 100 * h["axial_strain"]
    ax.plot(ea, h["mu_bar_in_band"], "-", label=r"inside band")
    ax.plot(ea, h["mu_bar_out_band"], "--", label=r"outside band")
    if localization is not None:
        ax.axvline(100 * localization, color="0.5", linestyle=":", label="localization")
    ax.set_xlabel(r"global axial strain $\epsilon_a$ [%]")
    ax.set_ylabel(r"residual friction $\bar\mu$ (area average)")
    ax.set_title(title or r"Fig 14: $\bar\mu$ in and out of the band", fontsize=10)
    ax.legend()
    ax.grid(alpha=0.3)
    return plots.save(fig, path)


def fig15(runs, path):
    """runs: [(label, history path or dict)]."""
    plt = plots.pyplot()
    fig, ax = plt.subplots(figsize=(6, 4.2))
    styles = ["-", "--", "-.", ":", (0, (5, 1)), (0, (1, 1))]
    for k, (label, hist) in enumerate(runs):
        h = read_csv(hist) if not isinstance(hist, dict) else hist
        ax.plot(100 * h["axial_strain"], h["sigma1_sigma3"], linestyle=styles[k % len(styles)],
                label=label)
    ax.set_xlabel(r"global axial strain $\epsilon_a$ [%]")
    ax.set_ylabel(r"global stress ratio $\sigma_1/\sigma_3 = \sigma_a/\sigma_r$")
    ax.set_title("Fig 15: stress ratio, three models, two meshes")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return plots.save(fig, path)


def cell_polygons(mesh, n_cells):
    """Vertex coordinates (n_cells, nv, 2) [m] of the owned cells (geometry dofs of P1/P2 maps
    start with the vertices)."""
    from ...fem.compat import geometry_dofs

    nv = 3 if mesh.topology.cell_name() == "triangle" else 4
    poly = mesh.geometry.x[:, :2][geometry_dofs(mesh)[:n_cells, :nv]]
    if nv == 4:                      # dolfinx quads are tensor-ordered: make them a loop
        poly = poly[:, [0, 1, 3, 2]]
    return poly


def _panel(ax, polys, values, title, vmin=None, vmax=None):
    from matplotlib.collections import PolyCollection

    pc = PolyCollection(1e3 * polys, array=np.asarray(values), cmap="viridis", edgecolors="face",
                        linewidths=0.1)
    pc.set_clim(vmin, vmax)
    ax.add_collection(pc)
    ax.set_xlim(1e3 * polys[..., 0].min(), 1e3 * polys[..., 0].max())
    ax.set_ylim(1e3 * polys[..., 1].min(), 1e3 * polys[..., 1].max())
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(title, fontsize=9)
    return pc


def contour(polys, values, path, label, title):
    plt = plots.pyplot()
    fig, ax = plt.subplots(figsize=(3.8, 5.6))
    fig.colorbar(_panel(ax, polys, values, title), ax=ax, label=label)
    return plots.save(fig, path)


def models_side_by_side(panels, path, label, title):
    """panels: [(title, polygons, values)] on one colour scale (Figs 16 and 17 of `--compare`)."""
    plt = plots.pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(3.4 * len(panels) + 1, 5.6), squeeze=False,
                             constrained_layout=True)
    lo = min(float(np.min(v)) for _, _, v in panels)
    hi = max(float(np.max(v)) for _, _, v in panels)
    for ax, (name, polys, values) in zip(axes[0], panels):
        pc = _panel(ax, polys, values, name, lo, hi)
    fig.colorbar(pc, ax=list(axes[0]), label=label)
    fig.suptitle(title, fontsize=10)
    return plots.save(fig, path)


def end_contours(polys, fields, folder, tag):
    """Figs 16-17 from gathered cell polygons and fields (eps_s, q [Pa])."""
    contour(polys, fields["eps_s"], folder / "fig16_shear_strain.png", r"$\epsilon_s$",
            f"Fig 16: plastic shear strain at the end\n{tag}")
    contour(polys, fields["q"] / 1e3, folder / "fig17_q.png", "q [kPa]",
            f"Fig 17: deviatoric stress q at the end\n{tag}")


def band_evolution(frames, strains, first, path, width, height, nucleus, acoustic_deg, tag="",
                   panels=6):
    """log10 ε̇s at up to `panels` frames from frame `first` (the last one before the acoustic
    onset) on; each panel draws the acoustic prediction (band inclination `acoustic_deg` [deg],
    acute, leaning right) through `nucleus` [m], so a band that leaves that line shows it.
    frames: [(t, arrays)] with cell_xy [m] and rate; strains: their global axial strains."""
    import matplotlib.tri as mtri

    pick = np.unique(np.linspace(first, len(frames) - 1,
                                 min(panels, len(frames) - first)).round().astype(int))
    plt = plots.pyplot()
    fig, axes = plt.subplots(1, len(pick), figsize=(1.9 * len(pick) + 1, 3.9), squeeze=False,
                             constrained_layout=True)
    for ax, k in zip(axes[0], pick):
        t, arr = frames[k]
        xy, rate = 1e3 * arr["cell_xy"], np.maximum(arr["rate"], 1e-12)
        im = ax.tripcolor(mtri.Triangulation(xy[:, 0], xy[:, 1]), np.log10(rate / rate.max()),
                          shading="gouraud", cmap="viridis", vmin=-3, vmax=0)
        if acoustic_deg is not None:
            slope = np.tan(np.radians(acoustic_deg))
            x = np.array([0.0, 1e3 * width])
            for sign in (1.0, -1.0):
                ax.plot(x, 1e3 * nucleus[1] + sign * slope * (x - 1e3 * nucleus[0]), color="w",
                        lw=0.8, ls="--")
        ax.set_xlim(0, 1e3 * width)
        ax.set_ylim(0, 1e3 * height)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(f"εa {100 * strains[k]:.2f} %", fontsize=8)
    fig.colorbar(im, ax=list(axes[0]), label=r"$\log_{10}(\dot\epsilon_s/\max)$", shrink=0.8)
    fig.suptitle(f"shear strain rate; dashed: acoustic prediction {acoustic_deg:.1f}° through the "
                 "imperfection"
                 if acoustic_deg is not None else "shear strain rate", fontsize=9)
    if tag:
        fig.text(0.01, 0.01, tag, fontsize=7)
    return plots.save(fig, path)
