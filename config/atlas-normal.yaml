# The equal-pair normal atlas shipped with the package (src/bondcontact/surrogate/data/stiffness_atlas.nc) and
# the normal closed form's fit: the default grid's 20 Rb/Rp with the lateral atlas's 13 Ep/Eb and 10 gaps
# (config/atlas-lateral.yaml), nu = nu_b = 0.1, 0.2, 0.25, 0.3, 0.4 and four pairs with nu_b != nu_p: 23,400 cases;
# 100 check points and 40 next to the equator, the normal load and equal radii only. An overlay on
# config/config.yaml,
#   make atlas ATLAS_CONFIG=config/atlas-normal.yaml
# Denser than the default grid's 9 Ep/Eb and 7 gaps since FE scans through the twins (Rj/Ri = 1) of the unequal
# factor's check points (seeds 15, 17, 18) put the normal evaluator's largest errors, +0.79, -0.54 and +0.48 %, in the
# Ep/Eb cell 0.316-1 and the gap cell 0.116-0.3 (on either node of those cells 0.00-0.05 %; on every other axis's
# nodes unchanged), as they had been for the lateral loads (docs/atlas.md, "Thirteen Ep/Eb and ten gaps for the
# normal atlas").
atlas:
  build: true
  loads: [normal]
  radius_ratios: [1]
  modulus_ratios: [0.01, 0.0178, 0.0316, 0.1, 0.316, 0.562, 1.0, 1.78, 3.16, 10.0, 31.6, 56.2, 100.0]
  gap_ratios: [0.001, 0.00188, 0.00355, 0.00669, 0.0126, 0.0238, 0.0448, 0.0845, 0.159, 0.3]
  # 400, not the default grid's 60: the largest error the evaluator reports is the largest on these points, and on
  # 100 it was 0.12 % below Rb/Rp 0.98 where 240 other FE pairs (the unequal check points' twins) reached 0.36 %
  # (mostly pairs with nu_b != nu_p); the normal solves are cheap (120 points took 14 CPU-s)
  check_points: 400
  # and 40 with Rb/Rp in 0.98-1, as the lateral atlas has (config/atlas-lateral.yaml)
  check_points_near_equator: {from_bond_radius_ratio: 0.98, points: 40}
