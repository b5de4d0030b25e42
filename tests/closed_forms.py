"""Textbook closed-form references shared by the solver tests (independent of the package)."""

import math

import numpy as np


def linear_response(m, c, k, f0, f, w, x0, v0, t):
    """Solution of m x'' + c x' + k x = f0 + f cos(w t), x(0) = x0, x'(0) = v0 (underdamped).

    Returns
    -------
    x, v : ndarray
        Displacement and velocity at times ``t``.
    """
    wn = math.sqrt(k / m)
    zeta = c / (2 * math.sqrt(k * m))
    wd = wn * math.sqrt(1 - zeta**2)
    den = (k - m * w**2) ** 2 + (c * w) ** 2
    xc, xs = f * (k - m * w**2) / den, f * c * w / den
    xp = f0 / k + xc * np.cos(w * t) + xs * np.sin(w * t)
    vp = -xc * w * np.sin(w * t) + xs * w * np.cos(w * t)
    a = x0 - (f0 / k + xc)
    bb = (v0 - xs * w + zeta * wn * a) / wd
    env = np.exp(-zeta * wn * t)
    x = xp + env * (a * np.cos(wd * t) + bb * np.sin(wd * t))
    v = vp + env * (
        -zeta * wn * (a * np.cos(wd * t) + bb * np.sin(wd * t)) + wd * (-a * np.sin(wd * t) + bb * np.cos(wd * t))
    )
    return x, v
