# The equal-pair normal atlas shipped with the package (src/bondcontact/surrogate/data/stiffness_atlas.nc) and
# the normal closed form's fit: the default grid of config/config.yaml's atlas/ (20 x 9 x 7 Rb/Rp, Ep/Eb,
# Lc/Rp; nu = nu_b = 0.1, 0.2, 0.25, 0.3, 0.4 and four pairs with nu_b != nu_p: 11340 cases; 100 check points),
# the normal load and equal radii only. An overlay on config/config.yaml:
#   make atlas ATLAS_CONFIG=config/atlas-normal.yaml
atlas:
  build: true
  loads: [normal]
  radius_ratios: [1]
  # 100, not the default grid's 60: the largest error the evaluator reports is the largest on these points
  check_points: 100
