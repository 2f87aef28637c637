r"""The unequal-radius factor's change with :math:`\nu_b \ne \nu_p`, from an atlas holding such pairs at several
radius ratios (:class:`SplitCorrection`; used by :class:`bondcontact.surrogate.unequal.RadiusFactor`).

The factor's spline stands on pairs with :math:`\nu_b = \nu_p` and is taken at the mean :math:`\bar\nu`; its
reference (the two halves in series) is taken at the pair's own two ratios.  What neither carries is how the split
moves :math:`\ln(F/F_{ref})` itself: at a bond reaching near the smaller sphere's equator (Rb/Ri 0.97-0.98,
Rj/Ri 2.6-3.8) FE puts it at +0.6 to +0.8 % for the coupling, where the same point with equal ratios is within
0.04 % (docs/atlas.md, "The unequal factor with nu_b != nu_p").  As the equal-pair evaluator does for its own
split (:meth:`bondcontact.surrogate.evaluator.Atlas._pair_correction`),

.. math::  \ln\frac{F}{F_{ref}}(\nu_p, \nu_b) = \ln\frac{F}{F_{ref}}(\bar\nu, \bar\nu)
           + \ln r\,\bigl(A\,\Delta + B\,\Delta^2 + C\,\Delta(\bar\nu - \tfrac14)\bigr), \qquad \Delta = \nu_b - \nu_p,

with :math:`A, B, C` fitted at each node :math:`(\lambda, \beta, g, r > 1)` by least squares on the atlas's pairs
with :math:`\nu_b \ne \nu_p` (the default grid's four), against its own equal pairs interpolated along
:math:`\nu` to each pair's mean (a spline through its five ratios, at the same node: no other axis is
interpolated), and interpolated over :math:`(\xi(\lambda), \ln\beta, \ln g, \ln r)` by a tensor spline.  The
factor of a pair at :math:`r = 1` is 1 for every pair, so the terms are :math:`\ln r` times a spline over the
other radius nodes (as the factor's own spline is).
"""

from __future__ import annotations

import numpy as np

from .evaluator import NPAIRTERMS, clipped_points, fill_holes, open_dataset, pair_terms, tensor_spline, transform

__all__ = ["SplitCorrection"]


class SplitCorrection:
    """The three terms' splines for one load (``symbol``) of ``dataset``; ``reference(lam, mr, gap, nu, r, nub)``:
    the factor's reference :math:`F_{ref}` at node arrays.  ``splines`` is None where the dataset cannot determine
    them (fewer than three independent pairs with :math:`\\nu_b \\ne \\nu_p`, fewer than two equal pairs, or one
    radius ratio)."""

    def __init__(self, dataset, symbol: str, reference):
        from scipy.interpolate import make_interp_spline

        ds, self.source = open_dataset(dataset)
        self.splines = None
        nu, nub = ds.poisson.values, ds.poisson_bond.values
        split, equal = np.flatnonzero(nu != nub), np.flatnonzero(nu == nub)
        delta, mean = nub[split] - nu[split], 0.5 * (nub[split] + nu[split])
        design = np.stack([delta, delta**2, delta * (mean - 0.25)], axis=-1)
        ratios = np.sort(ds.radius_ratio.values)
        if (symbol not in ds or len(split) == 0 or np.linalg.matrix_rank(design) < NPAIRTERMS or len(equal) < 2
                or len(ratios) < 2 or ratios[0] != 1.0):
            return
        ds = ds.sortby("radius_ratio")
        order = equal[np.argsort(nu[equal])]
        dims = ("bond_radius_ratio", "modulus_ratio", "gap_ratio", "radius_ratio", "poisson_pair")
        k = ds[symbol].transpose(*dims).values  # (lam, mr, gap, r, pair)
        coords = [ds[d].values for d in dims[:4]]
        g = np.meshgrid(*coords, indexing="ij")
        with np.errstate(invalid="ignore", divide="ignore"):
            f = k / k[:, :, :, :1, :]  # the factor F = k(r)/k(1) of every pair at every node

            def y_of(q):  # ln(F/F_ref) of pair q
                return np.log(f[..., q] / reference(g[0], g[1], g[2], nu[q], g[3], nub[q]))

            y_equal = np.stack([y_of(q) for q in order], axis=-1)
            nus = nu[order]
            base = make_interp_spline(nus, fill_holes(y_equal), k=min(3, len(nus) - 1), axis=-1)
            d = np.stack([y_of(q) - base(m) for q, m in zip(split, mean)], axis=-1)[:, :, :, 1:]
        coef = pair_terms(d, design)
        rho = np.log(coords[3][1:])
        self.nodes = (*transform(coords[0], coords[1], coords[2], np.zeros(1))[:3], np.log(coords[3]))
        self.splines = tuple(tensor_spline((*self.nodes[:3], rho), fill_holes(coef[..., j]) / rho)[0]
                             for j in range(NPAIRTERMS))

    def __call__(self, x: np.ndarray, delta: np.ndarray, mean: np.ndarray) -> np.ndarray:
        r""":math:`\ln r\,(A\Delta + B\Delta^2 + C\Delta(\bar\nu - 1/4))` at rows ``x`` of
        :math:`(\xi(\lambda), \ln\beta, \ln g, \ln r)` (clipped to this atlas's box), ``delta`` :math:`= \nu_b -
        \nu_p`, ``mean`` :math:`= \bar\nu`."""
        xc = clipped_points(tuple(x.T), self.nodes)  # below the first radius node > 1 the splines extrapolate, as the
        a, b, c = (s(xc) for s in self.splines)  # factor's own: the terms vanish as ln r at r = 1
        return x[:, 3] * (a * delta + b * delta**2 + c * delta * (mean - 0.25))
