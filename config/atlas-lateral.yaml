# The equal-pair torsion, bending, shear and coupling atlas shipped with the package
# (src/bondcontact/surrogate/data/stiffness_atlas_lateral.nc) and the lateral closed forms' fit: an overlay on
# config/config.yaml,
#   make atlas ATLAS_CONFIG=config/atlas-lateral.yaml
# 20 x 13 x 10 x 9 = 23,400 cases per load and 100 check points: the default grid's (and the normal atlas's) 20 Rb/Rp;
# its nine Ep/Eb and 0.562 and 1.78, the log-midpoints either side of the spline's break at Ep = Eb (bending's largest
# evaluator error, 0.64 % on the check points with nine, sat next to it), and 0.0178 and 56.2, the log-midpoints of the
# end cells (FE scans through fresh points next to the equator put torsion's 0.5-0.6 % and shear's 0.3 % along Ep/Eb
# there); ten gaps log-spaced (the default grid's seven, ratio 2.59, left bending's and shear's evaluators 0.53-0.68 %
# off on fresh points against the 0.5 % goal, and leaving one gap out, the interpolation error of doubled spacing, gave
# them 2.3-2.8 % in the median over nodes, the largest of the axes: ratio 1.88 now); nu = nu_b = 0.1, 0.2, 0.25, 0.3,
# 0.4, the normal atlas's and the default grid's (with three, bending's 0.43 % at Ep/Eb 54, nu 0.356 next to the equator
# lay along nu), and the default grid's four pairs with nu_b != nu_p (the evaluator's nu_b - nu_p terms). docs/atlas.md
# has the measurements.
atlas:
  build: true
  rtol: 1.0e-3
  loads: [torsion, bending, shear, coupling]
  bond_radius_ratios: [0.02, 0.03, 0.045, 0.065, 0.09, 0.12, 0.16, 0.21, 0.27, 0.35, 0.45, 0.57, 0.7, 0.82, 0.92, 0.98, 0.993, 0.9985, 0.9999, 1.0]
  modulus_ratios: [0.01, 0.0178, 0.0316, 0.1, 0.316, 0.562, 1.0, 1.78, 3.16, 10.0, 31.6, 56.2, 100.0]
  gap_ratios: [0.001, 0.00188, 0.00355, 0.00669, 0.0126, 0.0238, 0.0448, 0.0845, 0.159, 0.3]
  poisson: [0.1, 0.2, 0.25, 0.3, 0.4]
  poisson_pairs: [[0.2, 0.3], [0.3, 0.2], [0.25, 0.4], [0.25, 0.1]]
  radius_ratios: [1]
  # 100, not 24 as before: the largest error of 24 points fell short of what 40 fresh points found (shear 0.37 %
  # against 0.58 %: benchmarks/study_fresh_points.py), and it is the error `--method atlas` reports
  check_points: 100
  # and 40 with Rb/Rp in 0.98-1: the errors there were up to 3x the box's (torsion 0.19-0.53 % on three samples
  # of 30 against 0.17 % on the 100), and a bond there is given their largest (studies.atlas_strata)
  check_points_near_equator: {from_bond_radius_ratio: 0.98, points: 40}
  check_seed: 14
