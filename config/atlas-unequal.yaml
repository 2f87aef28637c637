# The unequal-radius atlas shipped with the package (src/bondcontact/surrogate/data/stiffness_atlas_unequal.nc):
# every load at Rj/Ri = 1, 2 and 4 on a coarse grid, from which the evaluator takes the factor
# k(Rj/Ri)/k(1) that multiplies the dense equal-pair atlases (bondcontact.surrogate.unequal). An overlay on
# config/config.yaml,
#   make atlas ATLAS_CONFIG=config/atlas-unequal.yaml
# 7 x 5 x 3 x 3 x 3 = 945 cases per load: seven of the default grid's Rb/Rp, every other Ep/Eb (one per decade),
# three gaps (its ends and middle), nu = nu_b = 0.1, 0.25, 0.4. Coarse because the factor is smooth (0.36-1.9
# over this grid's FE; 0.9-1.3 on the trial geometry that chose the grid) and the full pair costs 2-3x the half
# model; its interpolation error is measured, not assumed: 16 check points at Rj/Ri drawn in (1, 4), each with
# its twin at Rj/Ri = 1 (bondcontact.studies.atlas.check_points). The packaged run (rebuilt at 1dc7a8e):
# 4,085 CPU-s of batches, the factor within 1.0 / 1.9 / 1.6 / 1.3 % (normal, torsion, bending, shear) on those
# points (docs/atlas.md).
atlas:
  build: true
  rtol: 1.0e-3
  loads: [normal, torsion, bending, shear, coupling]
  bond_radius_ratios: [0.02, 0.045, 0.09, 0.16, 0.27, 0.45, 0.7, 0.92, 1.0]
  modulus_ratios: [0.01, 0.0316, 0.1, 0.316, 1.0, 3.16, 10.0, 31.6, 100.0]
  gap_ratios: [0.001, 0.00416, 0.0173, 0.072, 0.3]
  poisson: [0.1, 0.25, 0.4]
  poisson_pairs: []
  radius_ratios: [1, 2, 4]
  check_points: 40
  check_seed: 15
