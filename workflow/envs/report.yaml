# Software of rules reproduction_report and manifest, for `snakemake --sdm conda`; the versions are
# requirements.lock's (Python 3.11). bondcontact itself: report.post-deploy.sh installs it from the checkout.
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python =3.11
  - pip
  - pip:
      - numpy==2.4.6
      - xarray==2026.9.0
      - netCDF4==1.7.5.1.post1
      - pyyaml==6.0.4
      - jinja2==3.1.6
      - docutils==0.22.4
      - rocrate==0.16.0
