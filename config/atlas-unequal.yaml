# The unequal-radius atlas shipped with the package (src/bondcontact/surrogate/data/stiffness_atlas_unequal.nc):
# every load at Rj/Ri = 1, 2 and 4 on a coarse grid, from which the evaluator takes the factor
# k(Rj/Ri)/k(1) that multiplies the dense equal-pair atlases (bondcontact.surrogate.unequal). An overlay on
# config/config.yaml,
#   make atlas ATLAS_CONFIG=config/atlas-unequal.yaml
# 9 x 9 x 8 x 3 x 3 = 5,832 cases per load: nine of the default grid's Rb/Rp, its nine Ep/Eb, eight gaps (its ends,
# middle and their geometric midpoints, and the midpoints 0.00204, 0.0355 and 0.147: FE along gap lines at Rj/Ri 4 put
# the factor's largest errors, 0.7-1.8 % at Rb/Ri 0.02-0.05, between gaps, where the series reference is continued
# outside the equal-pair atlases by the closed forms' ratio and swings with the gap; docs/atlas.md, "Where the factor's
# largest errors lie"), nu = nu_b = 0.1, 0.25, 0.4. Coarser than the equal-pair atlases because the full pair costs 2-3x
# the half model; the factor is interpolated relative to the pair's two halves in series
# (bondcontact.surrogate.unequal.series_references), which carries its steep fall where a stiff bond nearly reaches the
# smaller sphere's equator. Its interpolation error is measured, not assumed: 40 check points at Rj/Ri drawn in (1, 4),
# each with its twin at Rj/Ri = 1 (bondcontact.studies.atlas.check_points), seed 17: seeds 14 and 15 chose the grid and
# the reference, seed 16's worst points the three gaps. Before them (55c9699, refitted at 360848d): 1,184 CPU-s of
# solves; on seed 16 the factor within 0.19 / 0.13 / 0.73 / 0.75 / 0.40 % (normal / torsion / bending / shear /
# coupling; docs/atlas.md).
atlas:
  build: true
  rtol: 1.0e-3
  loads: [normal, torsion, bending, shear, coupling]
  bond_radius_ratios: [0.02, 0.045, 0.09, 0.16, 0.27, 0.45, 0.7, 0.92, 1.0]
  modulus_ratios: [0.01, 0.0316, 0.1, 0.316, 1.0, 3.16, 10.0, 31.6, 100.0]
  gap_ratios: [0.001, 0.00204, 0.00416, 0.0173, 0.0355, 0.072, 0.147, 0.3]
  poisson: [0.1, 0.25, 0.4]
  poisson_pairs: []
  radius_ratios: [1, 2, 4]
  check_points: 40
  check_points_near_equator: {from_bond_radius_ratio: 0.98, points: 0}   # the factor's error: one figure
  check_seed: 17
