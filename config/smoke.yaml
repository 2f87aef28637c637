# Coarse grid for CI and `make smoke`: the paper's case (config/config.yaml) on few points.

case:
  particle_radius: 7.5e-3
  particle_modulus: 6.0e+10
  poisson: 0.25
  poisson_bond: 0.25
  gap_ratio: 0.07
  overlap_ratio: 0.04

analytical:
  alpha: 4.0
  modulus_ratios: [0.2, 5.0]
  bond_radius_ratio_grid: {start: 0.1, stop: 1.0, num: 10}

fe:
  bond_radius_ratios: [0.05, 0.1, 0.2, 0.6, 1.0]   # the claim check's points
  modulus_ratios: [2.0]
  rtol: 1.0e-2
  loaded_section: [free, clamped]
  model: auto
  overlap_ratios_curve: [0.02, 0.04]
  jobs: per_modulus_ratio   # both sections in one job: each alone was mostly start-up

claims:
  tolerance_pp: 2.0
  modulus_ratios: [2.0]
  robustness:
    modulus_ratio: 2.0
    loaded_section: free
    gap_ratios: [0.01, 0.2]
    poissons: [0.25]

fields:
  bond_radius_ratios: [0.6]   # one panel of Fig. 11 (the paper config draws a-c): one job, not three
  modulus_ratio: 2.0
  mesh_scale: 1.0
  refined_mesh_scale: 0.5   # a finer mesh for the layer table (results/tables/layer_share), to show convergence

nonlinear:
  bond_radius_ratio: 0.2
  modulus_ratios: [0.2]
  laws: [neo_hookean]
  fillet_ratios: [0.0, 0.02]
  radius_study:
    law: neo_hookean
    fillet_ratios: []
  loaded_section: free
  overlap_ratios: [0.02, 0.04]
  mesh_scales: [2.0, 1.4142135624, 1.0]
  table_overlap_ratio: 0.04
  rtol_difference: 0.1
  max_cuts: 3
  jobs: one             # both paths in one job: each alone was mostly start-up

accuracy:
  cases:
    - {bond_radius_ratio: 0.6, modulus_ratio: 2.0}
  reference_scales: [1.0, 0.5, 0.25]   # axisymmetric P2 levels of the reference
  axisymmetric_p1_scales: [2.0]   # one level per ladder: each is a fresh interpreter
  axisymmetric_p2_scales: [2.0]
  solid3d_p1_scales: [2.0]
  solid3d_p2_scales: [2.0]
  paper_recipe: []

stiffness:
  bond_radius_ratios: [0.2, 0.6, 1.0]
  modulus_ratios: [2.0]
  loaded_section: [free, clamped]
  rtol: 1.0e-2
  table_bond_radius_ratios: [0.2, 0.6, 1.0]
  crosscheck_3d:
    modulus_ratio: 2.0
    cases:
      - {bond_radius_ratio: 0.6, mesh_scale: 2.0}   # levels 4.5, 3.0, 2.0: seconds

extremes:                  # the cheap groups: seconds
  groups: [closed_form, refused]
  jobs: one                # both groups in one job: each alone was mostly start-up

unequal:
  partner_radius_ratios: [1.0, 2.0]
  partner_modulus_ratios: [1.0, 0.5]
  bond_radius_ratios: [0.2, 1.0]
  modulus_ratio: 2.0
  loads: [normal, torsion]                # the cheapest lateral load: exercises the lateral dataset and figure
  jobs: one                               # the four partners in one job: each alone was mostly start-up

atlas:                     # a few seconds: the atlas workflow end to end on 2 x 2 x 1 cases
  build: true
  rtol: 1.0e-2
  loads: [normal, torsion, bending, shear, coupling]
  bond_radius_ratios: [0.2, 0.6]
  modulus_ratios: [0.5, 2.0]
  gap_ratios: [0.07]
  poisson: [0.25]
  poisson_pairs: []
  radius_ratios: [1, 2]
  check_points: 1
  check_points_near_equator: {from_bond_radius_ratio: 0.98, points: 0}
  check_seed: 14

plot:
  dpi: 100
  formats: [pdf, png]
