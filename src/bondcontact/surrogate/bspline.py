r"""A tensor-product spline evaluated a few axes at a time: :class:`TensorSpline`, scipy's ``NdBSpline`` whose
trailing axes are contracted with their own one-dimensional B-spline bases.

A tensor-product spline is separable,

.. math::  s(x_1, \dots, x_d) = \sum_{i_1 \dots i_d} c_{i_1 \dots i_d}\, B_{i_1}(x_1) \cdots B_{i_d}(x_d)
           = \sum_{i_{h+1} \dots i_d} \Big[\sum_{i_1 \dots i_h} c_{i_1 \dots i_d} B_{i_1}(x_1) \cdots B_{i_h}(x_h)\Big]
             B_{i_{h+1}}(x_{h+1}) \cdots B_{i_d}(x_d),

so the same values are scipy's spline of the first ``h`` axes with the others' coefficients as trailing columns,
each column then weighted by the basis of the remaining axes at the point.  scipy's ``evaluate_ndbspline``
costs about the number of B-spline terms of a point, :math:`\prod (k_j + 1)`, far more than the columns
those terms multiply: on 1e5 points a 4-D cubic spline of the normal atlas (256 terms, one column) took 0.167
CPU-s, its first three axes with the fourth's five coefficients as columns 0.059 s; the unequal-radius factor's
5-D spline (384 terms, five columns) 0.320 s, its first three axes with 30 columns 0.093 s (scipy 1.17,
random coefficients on the atlases' shapes).  The values are the same to round-off: only the order of the sum
differs (``tests/test_bspline.py``).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import BSpline, NdBSpline

__all__ = ["HEAD", "TensorSpline"]

#: the axes scipy evaluates; the rest are contracted with their bases (the atlases' first three: lam, beta, gap)
HEAD = 3
#: points per block (the head's values, every folded column, are held for a block at once)
BLOCK = 1 << 15


class TensorSpline(NdBSpline):
    """scipy's ``NdBSpline`` (the same constructor, attributes and values) whose value at points is its first
    :data:`HEAD` axes' spline, with the trailing axes' coefficients as columns, contracted with the trailing
    axes' one-dimensional bases (the module's docstring).  Derivatives, complex coefficients and splines of at
    most :data:`HEAD` axes take scipy's own evaluation."""

    def _head(self):
        head = self.__dict__.get("_head_spline")
        if head is None:
            c = self._c
            head = NdBSpline(self.t[:HEAD], c.reshape(c.shape[:HEAD] + (-1,)), self.k[:HEAD],
                             extrapolate=self.extrapolate)
            self.__dict__["_head_spline"] = head
        return head

    def __call__(self, xi, *, nu=None, extrapolate=None):
        ndim = len(self.k)
        if nu is not None or ndim <= HEAD or self._c.dtype.kind == "c":
            return super().__call__(xi, nu=nu, extrapolate=extrapolate)
        extrapolate = self.extrapolate if extrapolate is None else bool(extrapolate)
        xi = np.asarray(xi, dtype=float)
        if xi.shape[-1] != ndim:
            raise ValueError(f"Shapes: xi.shape={xi.shape} and ndim={ndim}")
        x = xi.reshape(-1, ndim)
        folded, trailing = self._c.shape[HEAD:ndim], self._c.shape[ndim:]
        bases = [BSpline(self.t[a], np.eye(m), self.k[a], extrapolate=extrapolate)
                 for a, m in zip(range(HEAD, ndim), folded)]
        head = self._head()
        out = np.empty((len(x), math.prod(trailing)))
        for start in range(0, len(x), BLOCK):
            xb = x[start:start + BLOCK]
            y = head(xb[:, :HEAD], extrapolate=extrapolate)  # (n, *folded, *trailing) flattened
            for a, (basis, m) in enumerate(zip(bases, folded), start=HEAD):
                y = np.einsum("nmr,nm->nr", y.reshape(len(xb), m, -1), basis(xb[:, a]))
            out[start:start + BLOCK] = y
        return out.reshape(xi.shape[:-1] + trailing)
