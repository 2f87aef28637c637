# Software of every rule, for `snakemake --sdm conda`. The default route
# (`make reproduce`) runs the rules in .venv, installed from requirements.lock;
# the versions below are that lock's (Python 3.11). bondcontact itself is on no
# index: bondcontact.post-deploy.sh installs it from the checkout.
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python =3.11
  - pip
  - pip:
      - numpy==2.4.6
      - scipy==1.17.1
      - scikit-fem==12.0.2
      - gmsh==4.15.2
      - xarray==2026.9.0
      - netCDF4==1.7.5.1.post1
      - matplotlib==3.11.2
      - jsonschema==4.26.0
      - pyyaml==6.0.4
      - pyamg==5.4.1
      - rocrate==0.16.0
