"""Write the stiffnesses of an atlas dataset alone (no estimates, convergence flags or per-case times), for the
package: how src/bondcontact/surrogate/data/stiffness_atlas_default.nc is made from the default grid's
`make atlas` output, whose pairs with nu_b != nu_p the unequal factor takes (bondcontact.surrogate.unequal_pairs).

    .venv/bin/python ci/subset_atlas.py results/datasets/stiffness_atlas.nc \
        src/bondcontact/surrogate/data/stiffness_atlas_default.nc
"""
import sys
from datetime import datetime, timezone
from pathlib import Path

import xarray as xr

SYMBOLS = ("kn", "kt", "kb", "ks", "ksb")

src, out = sys.argv[1:3]
with xr.open_dataset(src) as ds:
    sub = ds[[s for s in SYMBOLS if s in ds]].load()
    sub.attrs = dict(ds.attrs)
now = datetime.now(timezone.utc).isoformat(timespec="seconds")
sub.attrs["subset"] = (f"the stiffnesses of the atlas dataset {Path(src).name} alone (its estimates, convergence flags "
                       "and per-case times are in that file): the unequal factor's change with nu_b != nu_p needs only them")
sub.attrs["history"] = f"{sub.attrs.get('history', '')}\n{now} ci/subset_atlas.py: the stiffnesses alone".strip()
sub.to_netcdf(out, encoding={v: {"zlib": True, "complevel": 9, "shuffle": True} for v in sub.data_vars})
