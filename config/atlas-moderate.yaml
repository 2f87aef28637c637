# A smaller equal-pair normal atlas (the packaged one until 2026-12-17, when config/atlas-normal.yaml's
# default-grid run replaced it): an overlay on config/config.yaml,
#   make atlas ATLAS_CONFIG=config/atlas-moderate.yaml
# 7 x 5 x 3 x 3 = 315 cases and 40 check points, about an hour on a loaded 2-core machine.
atlas:
  build: true
  rtol: 1.0e-3
  bond_radius_ratios: [0.02, 0.045, 0.12, 0.27, 0.57, 0.92, 1.0]
  modulus_ratios: [0.01, 0.1, 1.0, 10.0, 100.0]
  gap_ratios: [0.001, 0.0173, 0.3]
  poisson: [0.1, 0.25, 0.4]
  poisson_pairs: []
  radius_ratios: [1]
  check_points: 40
  check_seed: 14
