# The unequal-radius atlas shipped with the package (src/bondcontact/surrogate/data/stiffness_atlas_unequal.nc):
# every load at Rj/Ri = 1, 2 and 4 on a coarse grid, from which the evaluator takes the factor
# k(Rj/Ri)/k(1) that multiplies the dense equal-pair atlases (bondcontact.surrogate.unequal). An overlay on
# config/config.yaml,
#   make atlas ATLAS_CONFIG=config/atlas-unequal.yaml
# 11 x 9 x 8 x 3 x 5 = 11,880 cases per load: eleven Rb/Rp (nine of the default grid's and 0.98, 0.9985 from the
# lateral atlas's), the default grid's nine Ep/Eb, eight gaps (its ends, middle and their geometric midpoints, and the
# midpoints 0.00204, 0.0355 and 0.147: FE along gap lines at Rj/Ri 4 put the factor's largest errors, 0.7-1.8 % at
# Rb/Ri 0.02-0.05, between gaps, where the series reference is continued outside the equal-pair atlases by the closed
# forms' ratio and swings with the gap; docs/atlas.md, "Where the factor's largest errors lie"), nu = nu_b = 0.1,
# 0.25, 0.4, and Rj/Ri 1, 2, 4 with their geometric midpoints 1.414 and 2.828 (FE scans through seed 17's worst
# points, shear 0.93 % at Rb/Ri 0.9989, Rj/Ri 2.9 and the coupling 0.79 % at Rj/Ri 1.35, put them in the Rb/Ri cell
# 0.92-1 and between the radius nodes: on a node of either they fell to 0.03-0.29 %). Coarser than the equal-pair
# atlases because the full pair costs 2-3x the half model; the factor is interpolated relative to the pair's two
# halves in series (bondcontact.surrogate.unequal.series_references), which carries its steep fall where a stiff bond
# nearly reaches the smaller sphere's equator. Its interpolation error is measured, not assumed: 40 check points at
# Rj/Ri drawn in (1, 4), each with its twin at Rj/Ri = 1 (bondcontact.studies.atlas.check_points), seed 18, drawn
# after this grid was chosen: seeds 14 and 15 chose the grid and the reference, seed 16's worst points the three gaps,
# seed 17's the two Rb/Rp and the two radius ratios. Before them (8 gaps, 9 Rb/Rp, 3 Rj/Ri, 1ca9e0b): 1,945 CPU-s; on
# seed 17 the factor within 0.39 / 0.13 / 0.09 / 0.93 / 0.79 % (normal / torsion / bending / shear / coupling;
# docs/atlas.md). Built at 3b7d3ff: 4,170 CPU-s of solves; on seed 18 the factor within 0.16 / 0.14 / 0.86 / 0.42 /
# 0.76 % (bending at Rb/Rj 0.009, below the equal-pair atlases; the coupling at a point with nu_b != nu_p, which this
# atlas does not hold: -0.08 % there with equal ratios).
# Refitted with the series reference continued along the bond's ray below Rb/Rp 0.02 (docs/atlas.md, "The series
# reference continued along the bond's ray"): on seed 18 0.16 / 0.16 / 0.40 / 0.13 / 0.76 %.
atlas:
  build: true
  rtol: 1.0e-3
  loads: [normal, torsion, bending, shear, coupling]
  bond_radius_ratios: [0.02, 0.045, 0.09, 0.16, 0.27, 0.45, 0.7, 0.92, 0.98, 0.9985, 1.0]
  modulus_ratios: [0.01, 0.0316, 0.1, 0.316, 1.0, 3.16, 10.0, 31.6, 100.0]
  gap_ratios: [0.001, 0.00204, 0.00416, 0.0173, 0.0355, 0.072, 0.147, 0.3]
  poisson: [0.1, 0.25, 0.4]
  poisson_pairs: []
  radius_ratios: [1, 1.414, 2, 2.828, 4]
  check_points: 40
  check_points_near_equator: {from_bond_radius_ratio: 0.98, points: 0}   # the factor's error: one figure
  check_seed: 18
