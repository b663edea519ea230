# Dispersion of the real two-stage Aerobee 150A (config/vehicle/aerobee_150a_two_stage.yaml:
# booster stages[0], sustainer stages[1]) for config/scenarios/aerobee150a_two_stage.yaml.
# Format: docs/dispersion.md. The project's sources (shared data: the design summary NASA
# CR-75752 extract, mass breakdown, thrust curves, drag and CP curves) give no uncertainty for
# any of these inputs, so every sigma below is a stated ESTIMATE, chosen as one sigma of the
# run-to-run (not the modelling) scatter; "source" says what each rests on.
name: aerobee150a
description: >-
  Aerobee 150A, booster and sustainer: motors, misalignments, masses, aerodynamics of the stack
  and of the sustainer, the spent booster's drag, launcher, atmosphere and a residual wind.
  One-sigma estimates.
# How accurately each flight is integrated (the scenario's integration keys, for the samples and
# the nominal alike): the scenario's own rtol = atol = 1e-6 spends most of its steps holding the
# small lateral velocity (a nose-first rocket's v and w, m/s) to 1e-6 m/s. Chosen by
# `.venv/bin/python bench/bench_dispersion.py --tolerance-study 6` (docs/dispersion.md): against
# rtol = atol = 1e-9 on the nominal and six samples, these settings moved the sustainer's impact
# by at most 16.3 m, the booster's by 0.24 m and the apogee by 6.1 m, for 0.0007 of the 1-sigma
# impact ellipse's semi-axis, with 3.5 times fewer derivative evaluations.
integration:
  rtol: 1.0e-5
  atol: 1.0e-4
  atol_by_state: {velocity: 1.0e-2}
  max_step_s: 5.0
  source: tolerance study, bench/bench_dispersion.py --tolerance-study
inputs:
  # ---- motors
  - name: sustainer_thrust_scale
    paths: ['vehicle.stages[1].propulsion.thrust_table.thrust_n']
    mode: scale
    sigma: 0.01
    truncate: [0.95, 1.05]
    source: estimate, 1 % thrust level of the pressure-fed liquid sustainer (run-to-run)
  - name: sustainer_burn_time_scale
    paths: ['vehicle.stages[1].propulsion.thrust_table.time_s', 'vehicle.stages[1].propulsion.burn_time_s']
    mode: scale
    sigma: 0.01
    truncate: [0.95, 1.05]
    source: estimate, 1 % burn time; the propellant load is its own input
  - name: booster_thrust_scale
    paths: ['vehicle.stages[0].propulsion.thrust_table.thrust_n']
    mode: scale
    sigma: 0.02
    truncate: [0.9, 1.1]
    source: estimate, 2 % thrust level of the solid booster (grain temperature, lot)
  - name: booster_burn_time_scale
    paths: ['vehicle.stages[0].propulsion.thrust_table.time_s', 'vehicle.stages[0].propulsion.burn_time_s']
    mode: scale
    sigma: 0.02
    truncate: [0.9, 1.1]
    source: estimate, 2 % burn time of the solid booster, drawn apart from its thrust
  - name: sustainer_thrust_misalignment_deg
    paths: ['perturbations.stages.sustainer.thrust_misalignment_deg']
    mode: set
    distribution: rayleigh
    sigma: 0.05
    truncate: [0.0, 0.5]
    source: estimate, 0.05 deg per axis (chamber alignment)
  - name: sustainer_thrust_misalignment_azimuth_deg
    paths: ['perturbations.stages.sustainer.thrust_misalignment_azimuth_deg']
    mode: set
    distribution: uniform
    low: 0.0
    high: 360.0
    source: no preferred direction
  - name: booster_thrust_misalignment_deg
    paths: ['perturbations.stages.booster.thrust_misalignment_deg']
    mode: set
    distribution: rayleigh
    sigma: 0.1
    truncate: [0.0, 1.0]
    source: estimate, 0.1 deg per axis (a solid motor's nozzle and the interstage)
  - name: booster_thrust_misalignment_azimuth_deg
    paths: ['perturbations.stages.booster.thrust_misalignment_azimuth_deg']
    mode: set
    distribution: uniform
    low: 0.0
    high: 360.0
    source: no preferred direction
  # ---- fins: one rigging error of the sustainer's canted fins, in both configurations
  - name: fin_cant_error_deg
    paths: ['perturbations.stages.booster.fin_cant_deg', 'perturbations.stages.sustainer.fin_cant_deg']
    mode: set
    mean: 0.0
    sigma: 0.01
    truncate: [-0.05, 0.05]
    source: estimate, 0.01 deg (10 % of the 0.0975 deg cant that spins the rocket up)
  # ---- masses and CG
  - name: payload_mass_offset_kg
    paths: ['vehicle.stages[1].mass.payload.mass_kg']
    mode: offset
    sigma: 0.5
    source: estimate, a weighed payload (the scenario sets the nominal)
  - name: payload_cg_offset_m
    paths: ['vehicle.stages[1].mass.payload.x_cg_m']
    mode: offset
    sigma: 0.02
    source: estimate, 2 cm
  - name: sustainer_structure_mass_offset_kg
    paths: ['vehicle.stages[1].mass.tank_assembly.mass_kg']
    mode: offset
    sigma: 0.75
    source: estimate, 1 % of the 74 kg tank assembly
  - name: sustainer_propellant_scale
    paths: ['vehicle.stages[1].mass.fuel.mass_kg', 'vehicle.stages[1].mass.oxidizer.mass_kg']
    mode: scale
    sigma: 0.005
    truncate: [0.98, 1.02]
    source: estimate, 0.5 % propellant load (tanking)
  - name: booster_grain_scale
    paths: ['vehicle.stages[0].mass.grain.mass_kg']
    mode: scale
    sigma: 0.005
    truncate: [0.98, 1.02]
    source: estimate, 0.5 % grain mass
  # ---- aerodynamics
  - name: stack_drag_scale
    paths: ['perturbations.stages.booster.drag_scale']
    mode: set
    mean: 1.0
    sigma: 0.05
    truncate: [0.8, 1.2]
    source: estimate, 5 % on the stack's drag (measured curve with booster)
  - name: sustainer_drag_scale
    paths: ['perturbations.stages.sustainer.drag_scale']
    mode: set
    mean: 1.0
    sigma: 0.05
    truncate: [0.8, 1.2]
    source: estimate, 5 % on the sustainer's measured drag curves
  - name: stack_normal_force_scale
    paths: ['perturbations.stages.booster.normal_force_scale']
    mode: set
    mean: 1.0
    sigma: 0.05
    truncate: [0.8, 1.2]
    source: estimate, 5 % normal-force slope of the stack, centre of pressure kept
  - name: sustainer_normal_force_scale
    paths: ['perturbations.stages.sustainer.normal_force_scale']
    mode: set
    mean: 1.0
    sigma: 0.05
    truncate: [0.8, 1.2]
    source: estimate, 5 % normal-force slope of the sustainer, centre of pressure kept
  - name: booster_tumbling_cd_scale
    paths: ['vehicle.stages[0].separation.cd']
    mode: scale
    sigma: 0.2
    truncate: [0.5, 1.5]
    source: estimate, 20 % on the spent booster's drag coefficient (attitude unknown)
  # ---- launcher
  - name: elevation_offset_deg
    paths: ['launch.elevation_deg']
    mode: offset
    sigma: 0.1
    truncate: [-0.5, 0.5]
    source: estimate, launcher setting and tower alignment
  - name: azimuth_offset_deg
    paths: ['launch.azimuth_deg']
    mode: offset
    sigma: 0.2
    truncate: [-1.0, 1.0]
    source: estimate, launcher setting
  # ---- atmosphere
  - name: density_scale
    paths: ['perturbations.density_scale']
    mode: set
    mean: 1.0
    sigma: 0.02
    truncate: [0.9, 1.1]
    source: estimate, day-to-day departure from US76 below about 30 km
wind:
  scale:
    sigma: 0.15
    truncate: [0.5, 1.5]
    source: estimate, measured-wind scale error (acts on the scenario's wind profile only)
  residual:
    sigma_m_s: 1.5
    correlation_height_m: 1500.0
    step_m: 500.0
    top_m: 20000.0
    source: estimate, the wind unknown at launch (residual after the sounding), per component
  # Dryden gusts (MIL-F-8785C, the core's wind.turbulence) with a seed drawn per sample; off here:
  # light gusts took 35 642 derivative evaluations for the two-stage flight of seed 3, 15 818 without
  # turbulence: {severity: light}
