# The paper's case: Pilkavicius, Kacianauskas & Norkus (2012), Sects. 3-4.
# Every field, its unit and its allowed range: workflow/schemas/config.schema.yaml.

case:
  particle_radius: 7.5e-3    # Rp [m], "average radius of real granite particles" (Sect. 3)
  # Ep [Pa]. The paper gives only ratios Ep/Eb; 60 GPa is a granite-like value.
  # Every force is linear in Ep, so the normalised outputs do not depend on it.
  particle_modulus: 6.0e+10
  poisson: 0.25              # nu of the particles (Sect. 4.1)
  poisson_bond: 0.25         # nu of the bond (Sect. 4.1: nu_i = nu_j = nu_b)
  gap_ratio: 0.07            # Lc/Rp (Sect. 3)
  overlap_ratio: 0.04        # h/Rp, i.e. u = 0.02 Rp per sphere (Sects. 3, 4.1)

analytical:
  alpha: 4.0                 # k = alpha E R, full 3D sphere (Eq. 10)
  modulus_ratios: [0.2, 0.5, 1.0, 2.0, 5.0]    # Ep/Eb, Fig. 6a-e
  bond_radius_ratio_grid: {start: 0.01, stop: 1.0, num: 100}   # Rb/Rp = 0.01, 0.02, ..., 1.0

fe:
  # Fig. 12; the claim check needs 0.05, 0.1, 0.2, 0.6 and 1.0 (config claims)
  bond_radius_ratios: [0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
  modulus_ratios: [2.0, 5.0]                                                          # Fig. 12a-b
  rtol: 1.0e-3
  loaded_section: [free, clamped]
  model: auto
  # h/Rp of the force-displacement curves (Figs. 9-10); the origin h = 0 is not solved.
  overlap_ratios_curve: [0.004, 0.008, 0.012, 0.016, 0.02, 0.024, 0.028, 0.032, 0.036, 0.04]
  jobs: per_section         # one job per Ep/Eb and loaded section: a cluster runs them side by side

# The claim check of Sect. 4.2 (results/tables/claims.*) and its robustness (results/tables/claims_robustness.*).
claims:
  tolerance_pp: 2.0          # a reading reproduces a claimed percentage within +-2 percentage points
  modulus_ratios: [2.0, 5.0]  # Ep/Eb checked: the paper's 2 (Fig. 10) and 5 (Fig. 12b); each one of fe/modulus_ratios
  robustness:                # a small FE grid: does any gap or nu bring the alpha = 4 models within reach?
    modulus_ratio: 2.0
    loaded_section: free
    gap_ratios: [0.01, 0.07, 0.2]   # Lc/Rp
    poissons: [0.1, 0.25, 0.4]      # nu of particles and bond

fields:
  bond_radius_ratios: [0.2, 0.6, 1.0]   # Fig. 11a-c
  modulus_ratio: 2.0
  mesh_scale: 0.5
  refined_mesh_scale: 0.25   # a finer mesh for the layer table (results/tables/layer_share), to show convergence

# Fig. 9 (Sect. 4.2): finite-strain against geometrically linear FE, Rb/Rp = 0.2. One job per Ep/Eb, law and
# fillet radius (results/fe/nonlinear/), merged into results/datasets/fe_nonlinear.nc.
nonlinear:
  bond_radius_ratio: 0.2
  # the paper's number, 0.2 (a bond 5 x stiffer than the particles), and its words, "the weakest bond" (Fig. 6: 5)
  modulus_ratios: [0.2, 5.0]
  laws: [neo_hookean, saint_venant_kirchhoff]
  # meniscus radius at the bond's edge over Rp, for every Ep/Eb and law; 0 is the paper's sharp cylinder
  # (bondcontact.fem.mesh2d.fillet_points)
  fillet_ratios: [0.0, 0.02]
  radius_study:               # more radii for one law, at every Ep/Eb: how the answer depends on the radius
    law: neo_hookean
    fillet_ratios: [0.01, 0.04]
  loaded_section: free
  # h/Rp along one loading path, up to the paper's maximum 2 u = 0.04 Rp; the origin h = 0 is not solved
  overlap_ratios: [0.01, 0.02, 0.03, 0.04]
  # meshes refined by 1/sqrt(2) (Richardson)
  mesh_scales: [2.0, 1.4142135624, 1.0, 0.7071067812, 0.5, 0.3535533906]
  table_overlap_ratio: 0.04   # the paper's maximum overlap, 2 u = 0.04 Rp
  rtol_difference: 0.1        # the difference is converged when error estimate and last change are < 10 % of it
  max_cuts: 3                 # a path's end (limit point) is located to 0.01 Rp / 2**3
  jobs: per_case              # one job per loading path: they run side by side

accuracy:                  # the speed-accuracy study (issue 4): error against cost per model and element
  cases:
    - {bond_radius_ratio: 0.6, modulus_ratio: 2.0}
    - {bond_radius_ratio: 0.05, modulus_ratio: 0.2}   # the hardest: a small, stiff bond
  reference_scales: [0.25, 0.125, 0.0625]   # axisymmetric P2 levels of the reference
  axisymmetric_p1_scales: [2.0, 1.0, 0.5, 0.25, 0.125]
  axisymmetric_p2_scales: [2.0, 1.0, 0.5, 0.25]
  solid3d_p1_scales: [2.0, 1.414, 1.0, 0.707, 0.5]
  solid3d_p2_scales: [2.0, 1.414, 1.0, 0.707]
  paper_recipe: [axisymmetric]   # the 3D paper mesh is about a million dofs: benchmarks/bench_solid3d.py

stiffness:                 # the bond's full stiffness (docs/bond-stiffness.md): kn, kt, kb, ks, coupling
  bond_radius_ratios: [0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]   # the paper's grid (Fig. 12)
  modulus_ratios: [0.2, 1.0, 2.0, 5.0]
  loaded_section: [free, clamped]
  rtol: 1.0e-3
  table_bond_radius_ratios: [0.2, 0.6, 1.0]   # results/tables/stiffness_dem.md: FE over each DEM formula
  crosscheck_3d:             # the 3D model with the same section motions (results/tables/stiffness_3d.md)
    modulus_ratio: 2.0
    cases:                   # mesh_scale: the finest of three 3D P2 levels of ratio 1.5
      - {bond_radius_ratio: 0.2, mesh_scale: 1.0}     # levels 2.25, 1.5, 1.0
      - {bond_radius_ratio: 0.6, mesh_scale: 1.0}
      # at Rb/Rp = 1 the 3D errors are below 1e-4 from level 1.5 on and change sign between 2.25 and 1.5
      # (torsion -3.4e-4, +9.2e-5, +6.1e-5): the ladder 2.25-1.0 is not in its asymptotic range, so one finer
      - {bond_radius_ratio: 1.0, mesh_scale: 0.667}   # levels 1.5, 1.0, 0.667

extremes:                  # the FE model at its extremes (docs/limits-and-extremes.md)
  groups: [single, thin_layer, equator, wide_gap, closed_form, refused]
  jobs: per_group          # one job per group: the slow ones run side by side

unequal:                   # unequal pairs (issue 12): particle i of case/ bonded to a partner j
  partner_radius_ratios: [1.0, 1.5, 2.0, 4.0]   # Rj/Ri
  partner_modulus_ratios: [1.0, 0.5]            # Ej/Ei, i.e. Ei/Ej = 1 and 2
  bond_radius_ratios: [0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]   # lambda = Rb/min(Ri, Rj) (Eq. 4)
  modulus_ratio: 2.0                            # Ei/Eb (Fig. 12a's)
  loads: [normal, torsion, bending, shear]      # the lateral loads add kt, kb, ks and the couplings
  jobs: per_partner                             # one job per partner: a new partner solves only that one

plot:
  dpi: 300
  formats: [pdf, png]

# The stiffness atlas (issue 14; docs/atlas.md): not part of `make reproduce`; `make atlas` sets
# build: true. Rb/min(Ri, Rj) denser at the small end and next to 1 (where a stiff bond reaching the
# equator stiffens steeply: 0.993, 0.9985, 0.9999 quarter the last cell, 0.98-1, in the evaluator's coordinate,
# where it had erred by up to 12 %; docs/atlas.md); Ep/Eb and Lc/Ri log-spaced. 20 x 9 x 7 x 9 = 11340
# equal-pair cases per load.
atlas:
  build: false
  rtol: 1.0e-3
  loads: [normal, torsion, bending, shear, coupling]
  bond_radius_ratios: [0.02, 0.03, 0.045, 0.065, 0.09, 0.12, 0.16, 0.21, 0.27, 0.35, 0.45, 0.57, 0.7, 0.82, 0.92, 0.98, 0.993, 0.9985, 0.9999, 1.0]
  modulus_ratios: [0.01, 0.0316, 0.1, 0.316, 1.0, 3.16, 10.0, 31.6, 100.0]
  gap_ratios: [0.001, 0.00259, 0.00669, 0.0173, 0.0448, 0.116, 0.3]
  poisson: [0.1, 0.2, 0.25, 0.3, 0.4]            # particles and bond alike
  poisson_pairs: [[0.2, 0.3], [0.3, 0.2], [0.25, 0.4], [0.25, 0.1]]   # (nu_p, nu_b) with nu_b != nu_p
  radius_ratios: [1, 2, 4]                       # Rj/Ri; unequal pairs are solved once the FE model takes them
  check_points: 60                               # FE points off the grid: the evaluator's and closed form's test set
  check_points_near_equator: {from_bond_radius_ratio: 0.98, points: 20}   # more there: a bond there is given their largest error
  check_seed: 14
