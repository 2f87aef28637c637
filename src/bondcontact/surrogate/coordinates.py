"""The coordinates the atlas evaluator interpolates in, apart from it (numpy only).

The atlas's check points are drawn uniformly in them (:func:`bondcontact.studies.atlas.check_points`), and
an atlas batch's code is ``studies/atlas.py``'s import closure: here, editing the evaluator does not rerun the
atlas's FE batches.  :mod:`bondcontact.surrogate.evaluator` re-exports both functions.
"""

from __future__ import annotations

import numpy as np

__all__ = ["inverse_lam", "transform"]


def transform(lam, mr, gap, nu):
    """The evaluator's coordinates of (Rb/Rp, Ep/Eb, Lc/Rp, nu): ln lam - (1 - lam)^(1/4) (its cells near lam = 1
    widened, where a bond reaching the equator changes the stiffness steeply), the logs of the two other ratios
    and nu itself."""
    lam = np.asarray(lam, dtype=float)
    return np.log(lam) - np.maximum(1.0 - lam, 0.0) ** 0.25, np.log(mr), np.log(gap), np.asarray(nu, dtype=float)


def inverse_lam(xi: float) -> float:
    """The Rb/Rp whose first coordinate (:func:`transform`) is ``xi`` (at most 0, at Rb/Rp = 1)."""
    from scipy.optimize import brentq

    return float(brentq(lambda lam: float(transform(lam, 1, 1, 0)[0]) - xi, 1e-12, 1.0))
