"""The normal closed form's fit converges: it stops on its tolerances, not its evaluation limit, and its constants
do not move when the data move by far less than the FE's own error."""

import numpy as np
import xarray as xr

from bondcontact.studies.atlas_fit import split
from bondcontact.surrogate import closed_form as cf


def test_the_fit_converges_and_is_stable_under_a_tiny_perturbation():
    # every 8th node of the packaged atlas's fit set (394 nodes, every axis still covered): ~2 s a fit.  The fit
    # stopped at its evaluation limit before (L-BFGS-B, 15,000 evaluations), and refitting the full fit set on data
    # moved by 1e-9 moved constants by up to 20 % (gap_spheres 0.126 -> 0.151); here both fits must end on a
    # tolerance (least_squares status 1-4; 0 is the evaluation limit) and agree to 1e-3 relative.  Where 1e-3 comes
    # from: measured 6.2e-5 on this subset (phi_width, the least determined on 394 nodes: 3.7e-6 on the atlas before
    # its rebuild at 8db2dc0; 2.4e-7 on the 3150 fit nodes), with the data moved by 1e-9 times random signs
    with xr.open_dataset(cf.CONSTANTS_FILE.with_name("stiffness_atlas.nc")) as ds:
        pts, k = split(ds.load(), None)["fit"]
    pts, k = {key: v[::8] for key, v in pts.items()}, k[::8]
    p1, info1 = cf.fit(pts, k)
    signs = np.random.default_rng(0).choice([-1.0, 1.0], k.size)
    p2, info2 = cf.fit(pts, k * (1.0 + 1e-9 * signs))
    for info in (info1, info2):
        assert info["status2"] > 0, info["stage2"]
        # the projected gradient of a cost starting near 1/2 (measured 1.5e-4, 2.9e-6)
        assert info["optimality2"] < 1e-2
    np.testing.assert_allclose(p2, p1, rtol=1e-3, atol=1e-6)  # atol: constants resting on a bound of 0 (1.2e-8)
