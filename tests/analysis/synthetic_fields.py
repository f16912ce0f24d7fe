"""Synthetic cell fields of the 80 × 140 mm sample for the band-analysis tests."""
import numpy as np

W, H, h = 0.08, 0.14, 0.002


def cells(seed=0):
    """Jittered grid of 'cells' over the 80 × 140 mm sample (areas h², jitter h/3)."""
    rng = np.random.default_rng(seed)
    x, y = np.meshgrid(np.arange(h / 2, W, h), np.arange(h / 2, H, h))
    xy = np.stack([x.ravel(), y.ravel()], axis=1) + rng.uniform(-h / 3, h / 3, (x.size, 2))
    return xy, np.full(len(xy), h * h)


def band_rate(xy, point, inclination_deg, width=0.006, lo=None, hi=None):
    """Gaussian-profile rate across a line; optionally limited along it to [lo, hi] (m)."""
    t = np.radians(inclination_deg)
    d = xy - np.asarray(point)
    across = d @ np.array([-np.sin(t), np.cos(t)])
    along = d @ np.array([np.cos(t), np.sin(t)])
    r = np.exp(-(across / (width / 2)) ** 2)
    if lo is not None:
        r *= (along >= lo) & (along <= hi)
    return r


def top_hat(inclination_deg, length, width, seed=0):
    """Jittered cells and the mask of a uniform band `width` × `length` [m] through the centre."""
    xy, area = cells(seed)
    t = np.radians(inclination_deg)
    d = xy - np.array([W / 2, H / 2])
    across, along = d @ np.array([-np.sin(t), np.cos(t)]), d @ np.array([np.cos(t), np.sin(t)])
    return xy, area, (np.abs(across) < width / 2) & (np.abs(along) < length / 2)
