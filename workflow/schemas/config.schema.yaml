$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  Configuration of the bondcontact workflow (config/config.yaml). Every numeric
  range equals the one in bondcontact.case.PARAMETERS (tests/test_config.py
  checks this); common.smk also rejects NaN and infinities, which JSON Schema
  cannot express.
type: object
additionalProperties: false
required: [case, analytical, fe, claims, fields, nonlinear, accuracy, stiffness, extremes, unequal, atlas, plot]
properties:
  case:
    description: The fixed scene of the paper (two equal spheres, Fig. 5, Sect. 3).
    type: object
    additionalProperties: false
    required: [particle_radius, particle_modulus, poisson, poisson_bond, gap_ratio, overlap_ratio]
    properties:
      particle_radius:
        description: Particle radius Rp, unit m.
        type: number
        exclusiveMinimum: 0.0
        maximum: 10.0
      particle_modulus:
        description: >-
          Particle Young's modulus Ep, unit Pa. Sets the scale of dimensional
          outputs only; every force is linear in Ep.
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0e+13
      poisson:
        description: Poisson's ratio of the particles, unit 1 (dimensionless).
        type: number
        minimum: 0.0
        maximum: 0.49
      poisson_bond:
        description: Poisson's ratio of the bond, unit 1 (dimensionless).
        type: number
        minimum: 0.0
        maximum: 0.49
      gap_ratio:
        description: Gap between the sphere surfaces on the axis over particle radius, Lc/Rp, unit 1.
        type: number
        minimum: 0.0
        maximum: 1.0
      overlap_ratio:
        description: Overlap h = u_i + u_j over particle radius, h/Rp, unit 1 (Eq. 5).
        type: number
        exclusiveMinimum: 0.0
        maximum: 0.2

  analytical:
    description: Sweep of the analytical models (Fig. 6).
    type: object
    additionalProperties: false
    required: [alpha, modulus_ratios, bond_radius_ratio_grid]
    properties:
      alpha:
        description: Particle stiffness factor alpha in k = alpha*E*R (Eq. 10), unit 1; 4 for full 3D spheres.
        type: number
        exclusiveMinimum: 0.0
        maximum: 1000.0
      modulus_ratios:
        description: Particle over bond Young's modulus, Ep/Eb, unit 1; one panel of Fig. 6 each.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: Ep/Eb, unit 1.
          type: number
          minimum: 1.0e-4
          maximum: 1.0e+4
      bond_radius_ratio_grid:
        description: Evenly spaced bond radius over particle radius, Rb/Rp (Eq. 4's lambda), unit 1.
        type: object
        additionalProperties: false
        required: [start, stop, num]
        properties:
          start:
            description: First Rb/Rp of the grid, unit 1; below stop.
            type: number
            exclusiveMinimum: 0.0
            maximum: 1.0
          stop:
            description: Last Rb/Rp of the grid, unit 1.
            type: number
            exclusiveMinimum: 0.0
            maximum: 1.0
          num:
            description: Number of grid points, unit 1.
            type: integer
            minimum: 2
            maximum: 100000

  fe:
    description: Finite-element sweeps (Figs. 9, 10, 12).
    type: object
    additionalProperties: false
    required: [bond_radius_ratios, modulus_ratios, rtol, loaded_section, model, overlap_ratios_curve, jobs]
    properties:
      bond_radius_ratios:
        description: Bond radius over particle radius, Rb/Rp, solved by FE, unit 1.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: Rb/Rp, unit 1.
          type: number
          exclusiveMinimum: 0.0
          maximum: 1.0
      modulus_ratios:
        description: Particle over bond Young's modulus, Ep/Eb, solved by FE, unit 1.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: Ep/Eb, unit 1.
          type: number
          minimum: 1.0e-4
          maximum: 1.0e+4
      rtol:
        description: Target relative error of the finite-element force, unit 1.
        type: number
        minimum: 1.0e-6
        maximum: 0.1
      loaded_section:
        description: >-
          Radial displacement on the loaded central sections (unit: none, a
          choice): free (the paper's symmetry conditions) or clamped.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: string
          enum: [free, clamped]
      model:
        description: >-
          Finite-element model (unit: none, a choice): auto picks the
          axisymmetric half model for the case's equal pair; axisymmetric_pair
          and 3d_pair mesh both spheres (no mid-plane symmetry), 3d one eighth.
        type: string
        enum: [auto, axisymmetric, axisymmetric_pair, 3d, 3d_pair]
      overlap_ratios_curve:
        description: Overlaps h/Rp of the force-displacement curves (Figs. 9-10), unit 1; h = 0 is the origin and is not solved.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: h/Rp, unit 1.
          type: number
          exclusiveMinimum: 0.0
          maximum: 0.2
      jobs:
        description: >-
          How the sweep is split into jobs (unit none, a choice): per_section (one job per Ep/Eb and
          loaded-section condition, so a cluster runs them side by side) or per_modulus_ratio (one job per
          Ep/Eb solving every condition of fe/loaded_section: on a small grid a job's start-up, about a
          second, costs more than its solves; config/smoke.yaml). Either way each Ep/Eb and condition has
          its own file, and adding an Ep/Eb solves only that one.
        type: string
        enum: [per_section, per_modulus_ratio]

  claims:
    description: >-
      The check of the paper's FE-versus-analytical claim (Sect. 4.2: 5.5 %, 11 %
      and 40 % at Rb/Rp = 1, 0.6 and < 0.2) under every reading tried
      (results/tables/claims.*), and its robustness over a small FE grid of gaps
      and Poisson's ratios (results/tables/claims_robustness.*).
    type: object
    additionalProperties: false
    required: [tolerance_pp, modulus_ratios, robustness]
    properties:
      tolerance_pp:
        description: >-
          A reading reproduces a claimed percentage when it lies within this many
          percentage points of it, unit percentage points.
        type: number
        exclusiveMinimum: 0.0
        maximum: 100.0
      modulus_ratios:
        description: >-
          Ep/Eb at which the claims are checked, unit 1; each must be one of
          fe/modulus_ratios (the check reads the FE dataset).
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: Ep/Eb, unit 1.
          type: number
          minimum: 1.0e-4
          maximum: 1.0e+4
      robustness:
        description: >-
          The FE grid of the robustness table: the claims' Rb/Rp (1, 0.6, 0.2)
          solved at fe/rtol for every gap and Poisson's ratio listed.
        type: object
        additionalProperties: false
        required: [modulus_ratio, loaded_section, gap_ratios, poissons]
        properties:
          modulus_ratio:
            description: Ep/Eb of the robustness grid, unit 1.
            type: number
            minimum: 1.0e-4
            maximum: 1.0e+4
          loaded_section:
            description: >-
              Radial displacement on the loaded central sections (unit: none, a
              choice): free (the paper's symmetry conditions) or clamped.
            type: string
            enum: [free, clamped]
          gap_ratios:
            description: Gaps Lc/Rp of the grid, unit 1.
            type: array
            minItems: 1
            uniqueItems: true
            items:
              description: Lc/Rp, unit 1.
              type: number
              minimum: 0.0
              maximum: 1.0
          poissons:
            description: Poisson's ratios of the grid (the same for particles and bond), unit 1.
            type: array
            minItems: 1
            uniqueItems: true
            items:
              description: nu, unit 1.
              type: number
              minimum: 0.0
              maximum: 0.49

  fields:
    description: >-
      Displacement fields on the meridian section (Fig. 11) from the
      axisymmetric model, and the check that the interface layer deforms
      uniformly.
    type: object
    additionalProperties: false
    required: [bond_radius_ratios, modulus_ratio, mesh_scale, refined_mesh_scale]
    properties:
      bond_radius_ratios:
        description: Rb/Rp of the panels of Fig. 11, unit 1.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: Rb/Rp, unit 1.
          type: number
          exclusiveMinimum: 0.0
          maximum: 1.0
      modulus_ratio:
        description: Ep/Eb of Fig. 11, unit 1.
        type: number
        minimum: 1.0e-4
        maximum: 1.0e+4
      mesh_scale:
        description: >-
          Mesh scale of the field solve (1 = default sizes, smaller is finer),
          unit 1.
        type: number
        exclusiveMinimum: 0.0
        maximum: 2.0
      refined_mesh_scale:
        description: >-
          A second, finer mesh scale: the layer table (results/tables/layer_share)
          is computed on both meshes so its convergence shows, unit 1.
        type: number
        exclusiveMinimum: 0.0
        maximum: 2.0

  nonlinear:
    description: >-
      Fig. 9 (Sect. 4.2): force against overlap along one loading path,
      finite-strain (total Lagrangian, hyperelastic) against geometrically
      linear, axisymmetric FE on a sequence of meshes, for every Ep/Eb, law and
      fillet radius listed (one file each; one job each, or one for all: jobs).
    type: object
    additionalProperties: false
    required: [bond_radius_ratio, modulus_ratios, laws, fillet_ratios, radius_study, loaded_section, overlap_ratios,
               mesh_scales, table_overlap_ratio, rtol_difference, max_cuts, jobs]
    properties:
      bond_radius_ratio:
        description: Bond radius over particle radius, Rb/Rp, unit 1 (the paper's 0.2).
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0
      modulus_ratios:
        description: >-
          Particle over bond Young's modulus, Ep/Eb, unit 1: the paper's number
          0.2 and the weakest bond of its Fig. 6, 5.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: Ep/Eb, unit 1.
          type: number
          minimum: 1.0e-4
          maximum: 1.0e+4
      laws:
        description: >-
          Finite-strain material laws (unit: none, a choice; bondcontact.fem.nonlinear.LAWS):
          neo_hookean, saint_venant_kirchhoff.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: string
          enum: [neo_hookean, saint_venant_kirchhoff]
      fillet_ratios:
        description: >-
          Radius of the meniscus (fillet) at the bond's edge over particle
          radius, unit 1; 0 is the paper's sharp cylinder. A radius must fit in
          the half bond (bondcontact.fem.mesh2d.fillet_points says how far).
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: fillet radius over Rp, unit 1.
          type: number
          minimum: 0.0
          maximum: 1.0
      radius_study:
        description: >-
          More fillet radii for one law, at every Ep/Eb of modulus_ratios: how
          the finite-strain difference and the linear force depend on the radius.
        type: object
        additionalProperties: false
        required: [law, fillet_ratios]
        properties:
          law:
            description: The law of the radius study (unit none, a choice).
            type: string
            enum: [neo_hookean, saint_venant_kirchhoff]
          fillet_ratios:
            description: Fillet radii over particle radius, unit 1 (may be empty).
            type: array
            uniqueItems: true
            items:
              description: fillet radius over Rp, unit 1.
              type: number
              minimum: 0.0
              maximum: 1.0
      loaded_section:
        description: >-
          Radial displacement on the loaded central sections (unit: none, a
          choice): free (the paper's symmetry conditions) or clamped.
        type: string
        enum: [free, clamped]
      overlap_ratios:
        description: >-
          Overlaps h/Rp along the loading path, increasing, unit 1; h = 0 is
          the origin and is not solved.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: h/Rp, unit 1.
          type: number
          exclusiveMinimum: 0.0
          maximum: 0.2
      mesh_scales:
        description: >-
          Mesh scales, coarsest first, shrinking by one constant ratio (three or
          more give Richardson error estimates), unit 1.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: Mesh scale (1 = default sizes, smaller is finer), unit 1.
          type: number
          exclusiveMinimum: 0.0
          maximum: 2.0
      table_overlap_ratio:
        description: >-
          The h/Rp of the nonlinearity and convergence tables
          (results/tables/fig9_*), one of overlap_ratios, unit 1.
        type: number
        exclusiveMinimum: 0.0
        maximum: 0.2
      rtol_difference:
        description: >-
          The finite-strain difference at table_overlap_ratio counts as
          mesh-converged when its Richardson error estimate and its last change
          are both below this fraction of it, unit 1.
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0
      max_cuts:
        description: >-
          Halvings of a failing load step (from 0.01 Rp) before the loading path
          is taken to end at a limit point, which is then located to
          0.01 Rp / 2**max_cuts; unit 1 (a count).
        type: integer
        minimum: 1
        maximum: 10
      jobs:
        description: >-
          How the loading paths are split into jobs (unit none, a choice): per_case (one job per Ep/Eb, law
          and fillet radius, so a cluster runs them side by side and adding one solves only that one) or one
          (every path in one job, each still in its own file: on a small grid a job's start-up, about a
          second, is a large part of its cost; config/smoke.yaml).
        type: string
        enum: [per_case, one]

  accuracy:
    description: >-
      The speed-accuracy study: each case solved by each model and element on
      a ladder of mesh scales, errors against a fine Richardson reference.
    type: object
    additionalProperties: false
    required: [cases, reference_scales, axisymmetric_p1_scales, axisymmetric_p2_scales, solid3d_p1_scales,
               solid3d_p2_scales, paper_recipe]
    properties:
      cases:
        description: The cases of the study.
        type: array
        minItems: 1
        items:
          description: One case of the study.
          type: object
          additionalProperties: false
          required: [bond_radius_ratio, modulus_ratio]
          properties:
            bond_radius_ratio:
              description: Rb/Rp, unit 1.
              type: number
              exclusiveMinimum: 0.0
              maximum: 1.0
            modulus_ratio:
              description: Ep/Eb, unit 1.
              type: number
              minimum: 1.0e-4
              maximum: 1.0e+4
      axisymmetric_p1_scales:
        description: Mesh scales of the axisymmetric P1 ladder (1 = default sizes, smaller is finer), unit 1.
        type: array
        uniqueItems: true
        items:
          description: Mesh scale, unit 1.
          type: number
          exclusiveMinimum: 0.0
          maximum: 2.0
      axisymmetric_p2_scales:
        description: Mesh scales of the axisymmetric P2 ladder (1 = default sizes, smaller is finer), unit 1.
        type: array
        uniqueItems: true
        items:
          description: Mesh scale, unit 1.
          type: number
          exclusiveMinimum: 0.0
          maximum: 2.0
      solid3d_p1_scales:
        description: Mesh scales of the 3D P1 (4-node tetrahedra) ladder (1 = default sizes, smaller is finer), unit 1.
        type: array
        uniqueItems: true
        items:
          description: Mesh scale, unit 1.
          type: number
          exclusiveMinimum: 0.0
          maximum: 2.0
      solid3d_p2_scales:
        description: Mesh scales of the 3D P2 (10-node tetrahedra) ladder (1 = default sizes, smaller is finer), unit 1.
        type: array
        uniqueItems: true
        items:
          description: Mesh scale, unit 1.
          type: number
          exclusiveMinimum: 0.0
          maximum: 2.0
      reference_scales:
        description: >-
          Three axisymmetric P2 mesh scales, each half the one before, whose
          Richardson extrapolation is the reference force, unit 1.
        type: array
        minItems: 3
        maxItems: 3
        items:
          description: Mesh scale, unit 1.
          type: number
          exclusiveMinimum: 0.0
          maximum: 2.0
      paper_recipe:
        description: >-
          Models (P2) also solved on the paper's mesh recipe (0.007 Rp near the
          interface, 0.07 Rp elsewhere); the 3D one costs about a million dofs.
        type: array
        uniqueItems: true
        items:
          type: string
          enum: [axisymmetric, 3d]

  stiffness:
    description: >-
      The bond's full stiffness (bondcontact.studies.stiffness; results/datasets/bond_stiffness.nc):
      normal, torsion, bending and shear stiffness and the shear-bending coupling, each with its estimate.
    type: object
    additionalProperties: false
    required: [bond_radius_ratios, modulus_ratios, loaded_section, rtol, table_bond_radius_ratios, crosscheck_3d]
    properties:
      bond_radius_ratios:
        description: Bond radius over particle radius, Rb/Rp, of the stiffness dataset, unit 1.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: Rb/Rp, unit 1.
          type: number
          exclusiveMinimum: 0.0
          maximum: 1.0
      modulus_ratios:
        description: Particle over bond Young's modulus, Ep/Eb, of the stiffness dataset (one job each), unit 1.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: Ep/Eb, unit 1.
          type: number
          minimum: 1.0e-4
          maximum: 1.0e+4
      loaded_section:
        description: >-
          Section components a load does not prescribe (unit: none, a choice): free (a frictionless
          platen) or clamped.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: string
          enum: [free, clamped]
      rtol:
        description: Target relative error of each finite-element stiffness, unit 1.
        type: number
        minimum: 1.0e-6
        maximum: 0.1
      table_bond_radius_ratios:
        description: Rb/Rp of the table of FE over each DEM code's formula (values of bond_radius_ratios), unit 1.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: Rb/Rp, unit 1.
          type: number
          exclusiveMinimum: 0.0
          maximum: 1.0
      crosscheck_3d:
        description: The 3D model with the same section motions against the axisymmetric stiffness (one job).
        type: object
        additionalProperties: false
        required: [modulus_ratio, cases]
        properties:
          modulus_ratio:
            description: Ep/Eb of the 3D ladders, unit 1.
            type: number
            minimum: 1.0e-4
            maximum: 1.0e+4
          cases:
            description: One 3D ladder per case (torsion, bending and shear each).
            type: array
            minItems: 1
            items:
              type: object
              additionalProperties: false
              required: [bond_radius_ratio, mesh_scale]
              properties:
                bond_radius_ratio:
                  description: Rb/Rp of the ladder, unit 1.
                  type: number
                  exclusiveMinimum: 0.0
                  maximum: 1.0
                mesh_scale:
                  description: Finest 3D mesh scale of three levels of ratio 1.5 (1 = default sizes), unit 1.
                  type: number
                  minimum: 0.02
                  maximum: 5.0

  extremes:
    description: >-
      The FE model at the extremes of its parameters (bondcontact.extremes;
      results/tables/extremes.csv and .md), every case solved at fe/rtol.
    type: object
    additionalProperties: false
    required: [groups, jobs]
    properties:
      groups:
        description: >-
          Groups of cases of bondcontact.extremes.GROUPS to solve, one file each
          (unit none, a choice); refused and closed_form take seconds, the others up to 2 minutes.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: string
          enum: [single, thin_layer, equator, wide_gap, closed_form, refused]
      jobs:
        description: >-
          How the groups are split into jobs (unit none, a choice): per_group (one job per group, so a
          cluster runs them side by side and adding a group solves only that one) or one (every group in
          one job, each still in its own file: for groups of seconds, whose job is mostly start-up;
          config/smoke.yaml).
        type: string
        enum: [per_group, one]

  unequal:
    description: >-
      Unequal pairs (issue 12): the FE normal stiffness of the particle i of
      case/ bonded to a partner sphere j of another radius and modulus (its
      Poisson's ratio the particle's), against the paper's Eqs. 9-14 evaluated
      for the same pair. Solved at fe/rtol with u_r free on the loaded sections.
    type: object
    additionalProperties: false
    required: [partner_radius_ratios, partner_modulus_ratios, bond_radius_ratios, modulus_ratio, loads, jobs]
    properties:
      partner_radius_ratios:
        description: Radius of the partner over the particle's, Rj/Ri, unit 1.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: Rj/Ri, unit 1.
          type: number
          minimum: 0.1
          maximum: 10.0
      partner_modulus_ratios:
        description: Young's modulus of the partner over the particle's, Ej/Ei, unit 1.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: Ej/Ei, unit 1.
          type: number
          minimum: 0.01
          maximum: 100.0
      bond_radius_ratios:
        description: Eq. 4's lambda = Rb/min(Ri, Rj) of the sweep, unit 1.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: lambda, unit 1.
          type: number
          exclusiveMinimum: 0.0
          maximum: 1.0
      modulus_ratio:
        description: Particle over bond Young's modulus, Ei/Eb, unit 1.
        type: number
        minimum: 1.0e-4
        maximum: 1.0e+4
      loads:
        description: >-
          Loads solved for every pair (unit none, a choice); normal is always solved, torsion, bending and
          shear add kt, kb, ks and the couplings to the dataset and the figure unequal_lateral.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: string
          enum: [normal, torsion, bending, shear]
      jobs:
        description: >-
          How the partners are split into jobs (unit none, a choice): per_partner (one job per
          Rj/Ri and Ej/Ei, so adding a partner solves only that one, and a cluster runs them side by side) or
          one (every partner in one job: on a small grid a job's start-up, about a second, costs more than
          its solves; config/smoke.yaml).
        type: string
        enum: [per_partner, one]

  atlas:
    description: >-
      The stiffness atlas (bondcontact.studies.atlas; results/datasets/stiffness_atlas.nc), its closed-form
      fit and its evaluator check. Not part of the default target: `make atlas` sets build to true.
    type: object
    additionalProperties: false
    required: [build, rtol, loads, bond_radius_ratios, modulus_ratios, gap_ratios, poisson, poisson_pairs,
               radius_ratios, check_points, check_points_near_equator, check_seed]
    properties:
      build:
        description: Include the atlas rules in the workflow (unit none, a switch); `make atlas` sets it.
        type: boolean
      rtol:
        description: Target relative error of every FE stiffness of the atlas, unit 1.
        type: number
        minimum: 1.0e-6
        maximum: 0.1
      loads:
        description: >-
          Loads to tabulate (unit none, a choice); a load no FE model computes yet is named in the
          dataset's attributes, not computed.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: string
          enum: [normal, torsion, bending, shear, coupling]
      bond_radius_ratios:
        description: Bond radius over the smaller sphere's radius, Rb/min(Ri, Rj), unit 1.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: Rb/min(Ri, Rj), unit 1.
          type: number
          exclusiveMinimum: 0.0
          maximum: 1.0
      modulus_ratios:
        description: Particle over bond Young's modulus, Ep/Eb, unit 1.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: Ep/Eb, unit 1.
          type: number
          minimum: 1.0e-4
          maximum: 1.0e+4
      gap_ratios:
        description: Gap between the sphere surfaces on the axis over Ri, Lc/Ri, unit 1.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: Lc/Ri, unit 1.
          type: number
          minimum: 0.0
          maximum: 1.0
      poisson:
        description: Poisson's ratios solved for particles and bond alike (nu_b = nu_p), unit 1.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: nu, unit 1.
          type: number
          minimum: 0.0
          maximum: 0.49
      poisson_pairs:
        description: Extra (nu_p, nu_b) pairs with nu_b != nu_p, unit 1.
        type: array
        uniqueItems: true
        items:
          type: array
          minItems: 2
          maxItems: 2
          items:
            description: nu_p then nu_b, unit 1.
            type: number
            minimum: 0.0
            maximum: 0.49
      radius_ratios:
        description: Sphere radius ratios Rj/Ri (sphere i the smaller), unit 1; unequal pairs are solved once the FE model takes them.
        type: array
        minItems: 1
        uniqueItems: true
        items:
          description: Rj/Ri, unit 1.
          type: number
          minimum: 1.0
          maximum: 10.0
      check_points:
        description: FE points drawn off the grid, for measuring the evaluator and the closed form, unit 1.
        type: integer
        minimum: 1
        maximum: 100000
      check_points_near_equator:
        description: >-
          More check points drawn with Rb/Rp from from_bond_radius_ratio to the grid's largest, where a stiff bond
          reaching the equator changes the stiffness steeply; a bond there is given their largest error
          (bondcontact.studies.atlas_strata).
        type: object
        additionalProperties: false
        required: [from_bond_radius_ratio, points]
        properties:
          from_bond_radius_ratio:
            description: Where the stratum begins, Rb/Rp, unit 1.
            type: number
            exclusiveMinimum: 0.0
            maximum: 1.0
          points:
            description: How many points it draws (0 none), unit 1.
            type: integer
            minimum: 0
            maximum: 100000
      check_seed:
        description: Seed of the check points' random draw, unit 1.
        type: integer
        minimum: 0
        maximum: 4294967295

  plot:
    description: Figure settings only; changing them re-draws figures without recomputing datasets.
    type: object
    additionalProperties: false
    required: [dpi, formats]
    properties:
      dpi:
        description: Resolution of raster figures, unit dots per inch.
        type: integer
        minimum: 50
        maximum: 1200
      formats:
        description: File formats written for every figure (unit none).
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: string
          enum: [pdf, png, svg]
