"""The onset field with the nucleating band's two readings and the acoustic prediction.

One panel per .npz of `onset_field.py`: the excess shear rate around the nucleus, the rays of
the principal-axis reading and of the ridge model (`analysis.nucleation`) over the scene's
annulus, and the acoustic (Rudnicki–Rice) angle at the onset step.

    PYTHONPATH=. python3 scripts/band_experiments/onset_figure.py OUT.png A.npz [B.npz ...]
"""
import sys

import numpy as np

from fenics_granular import plots
from fenics_granular.analysis.nucleation import incipient_angle, incipient_rays, ridge_rays

VIEW = 0.06          # m shown from the nucleus


def panel(ax, fn):
    d = np.load(fn)
    xy, area, rate, nucleus, h = d["xy"], d["area"], d["rate"], d["nucleus"], float(d["h"])
    inner, outer = float(d["inner"]), float(d["outer"])
    near = np.all(np.abs(xy - nucleus) < VIEW, axis=1)
    excess = np.clip(rate - np.sum(rate * area) / area.sum(), 0.0, None)
    dist = np.hypot(*(xy - nucleus).T)
    # the disc's own rate off the scale
    top = np.percentile(excess[(dist > inner) & (dist < outer)], 99)
    pts = 1e3 * (xy[near] - nucleus)
    ax.scatter(pts[:, 0], pts[:, 1], c=excess[near], vmin=0.0, vmax=top, s=max(1.0, 4.0 * h / 1e-3),
               cmap="magma_r", marker="s", linewidths=0)
    readings = {"principal axes": incipient_rays(xy, area, rate, nucleus, inner, outer, h),
                "ridge": ridge_rays(xy, area, rate, nucleus, inner, outer, h)}
    acoustic = float(d["inclinations"][0])
    r = 1e3 * np.array([inner, VIEW])
    for (label, rays), style in zip(readings.items(), ("C0-", "C2-")):
        a = np.radians(incipient_angle(rays))
        ax.plot(r * np.cos(a), r * np.sin(a), style, lw=1.5, label=f"{label} {np.degrees(a):.1f}°")
    a = np.radians(acoustic)
    ax.plot(r * np.cos(a), r * np.sin(a), "k--", lw=1, label=f"acoustic {acoustic:.1f}°")
    for radius in (inner, outer):
        t = np.linspace(0, np.pi / 2, 50)
        ax.plot(1e3 * radius * np.cos(t), 1e3 * radius * np.sin(t), ":", c="0.5", lw=0.8)
    ax.set(xlim=(0, 1e3 * VIEW), ylim=(0, 1e3 * VIEW), aspect="equal",
           xlabel="x from the nucleus [mm]",
           ylabel="y [mm]", title=f"{fn.rsplit('/', 1)[-1]} (h = {1e3 * h:g} mm)")
    ax.legend(fontsize=7, loc="lower right")


def main(out, files):
    plt = plots.pyplot()
    fig, axes = plt.subplots(1, len(files), figsize=(4.2 * len(files), 4.2), squeeze=False)
    for ax, fn in zip(axes[0], files):
        panel(ax, fn)
    plots.save(fig, out)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])
