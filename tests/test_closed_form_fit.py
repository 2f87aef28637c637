"""The normal closed form's fit converges: it stops on its tolerances, not its evaluation limit, and its constants
do not move when the data move by far less than the FE's own error."""

import numpy as np
import xarray as xr

from bondcontact.studies.atlas_fit import split
from bondcontact.surrogate import closed_form as cf


def test_the_fit_converges_and_is_stable_under_a_tiny_perturbation():
    # the packaged atlas's whole fit set (3150 nodes), as the rule atlas_fit fits it: ~7 s a fit.  The fit stopped
    # at its evaluation limit before (L-BFGS-B, 15,000 evaluations), and refitting on data moved by 1e-9 moved
    # constants by up to 20 % (gap_spheres 0.126 -> 0.151); here both fits must end on a tolerance (least_squares
    # status 1-4; 0 is the evaluation limit) and agree to 1e-5 relative (measured 2.4e-8, phi_width; the FE data's
    # own error is ~1e-3, so a 1e-9 move that shifted a constant by more would mean the fit does not determine it).
    # A subset does not do: with the form of 2026-12-18 (branch h21-kn) every 8th node took 905 Jacobians a fit
    # (36 s), and on every 4th the perturbed fit ran into the limit with uniform_psi_exponent 3.5 times off: 788
    # nodes do not determine it, 3150 do.  The fit also gives the packaged constants back (measured 4.3e-9).
    with xr.open_dataset(cf.CONSTANTS_FILE.with_name("stiffness_atlas.nc")) as ds:
        pts, k = split(ds.load(), None)["fit"]
    p1, info1 = cf.fit(pts, k)
    signs = np.random.default_rng(0).choice([-1.0, 1.0], k.size)
    p2, info2 = cf.fit(pts, k * (1.0 + 1e-9 * signs))
    for info in (info1, info2):
        assert info["status2"] > 0, info["stage2"]
        # the projected gradient of a cost starting near 1/2 (measured 3.4e-6 both)
        assert info["optimality2"] < 1e-2
    np.testing.assert_allclose(p2, p1, rtol=1e-5, atol=1e-8)  # atol: constants resting on a bound of 0
    packaged = [cf.constants()["closed_form"]["constants"][n] for n in cf.PARAMETER_NAMES]
    np.testing.assert_allclose(p1, packaged, rtol=1e-5, atol=1e-8)
