# Every number printed in /work/shared/spec/paper.tex (abstract, highlights, body, the
# three tables, captions), mapped to the ledger key that rebuilds it.
#
# Fields per claim: key (ledger key), quantity, locations (every place it is printed),
# unit (as printed), published (as printed), tolerance (a name defined below, each with
# its reason), fmt (how the paper prints it: a Python format spec, ',d' = 114{,}468,
# 'word'/'Word' = zero/Three, 'str'), scale/offset (printed = value * scale + offset,
# e.g. W -> kW), variant (letters; a second macro for a second printed format of the
# same key), config (fallback: a configured input read from config/config.yaml when no
# stage writes the key), why (why a number is not rebuilt), note.
#
# Table numbering: the issue and DESIGN.md call the tables 2, 3 and 4 (validation chain,
# stress-case parameters, ablation); LaTeX numbers this source's three tables 1-3.
# Keys starting with "text." are conventions of the prose (a unit basis, a version
# label) that no computation produces: they are reported "not rebuilt" with the reason
# and printed verbatim.

# Ledger-key prefix -> the stage (ledger file stem in config paper.stages) that writes it.
stage_of_prefix:
  stress: mechanism
  mechanism: mechanism
  plant: config
  nasa: nasa
  kuleuven: kuleuven
  gotion: battery
  p42a: battery
  control: control
  energyplus: energyplus
  fmu: fmu
  atlas: atlas
  variants: mechanism_variants
  text: none

tolerances:
  configured:
    compare: exact
    reason: configured input copied from the paper (Table 3 / text); any difference is a config edit, not a result.
  convention:
    compare: exact
    reason: a convention or label of the prose, not a result.
  mech_t_b:
    abs: 0.02
    reason: >-
      the mechanism claim is a 0.06 K crossing of the 40 C limit (39.96 -> 40.02 C); the tolerance must
      resolve it, so twice the printed precision (0.01 K).
  mech_spread:
    abs: 0.05
    reason: >-
      decoupled / gain-study peaks are read as 'invariant' or 'within 40.02-40.06 C'; 0.05 K keeps the
      statement's meaning (a crossing or not) while allowing the unpublished drive profile.
  mech_co2:
    abs: 5.0
    reason: >-
      peak CO2 is the steady state C_out + K/f (K ~ 240 ppm); 5 ppm covers rounding of K and C_out and
      still resolves the 22 ppm compliance margin at f = 0.43.
  mech_power:
    rel: 0.02
    reason: >-
      drive-mean bus powers depend on the drive profile, which the paper does not publish; 2 % (10-45 W)
      is well below the 46-453 W shifts that carry the claim.
  nominal_temperature:
    abs: 0.5
    reason: a nominal test temperature ('at 40 C'); the rebuilt value is the measured chamber/cell mean, which a controlled test holds within 0.5 K.
  data_count:
    compare: exact
    reason: counts of a fixed public data set are deterministic; an embedded sample gives other counts and is flagged synthetic.
  data_stat:
    rel: 0.005
    reason: a statistic of a fixed public file reproduces to its printed digits when the same file is read (0.5 %).
  fit_param:
    rel: 0.05
    reason: >-
      least-squares fit of a first-order electrothermal model to one test: 5 % is the typical spread
      between fit windows and initial guesses.
  fit_rmse:
    abs: 0.05
    reason: fit residual; 0.05 K is below thermocouple resolution (~0.1 K).
  fade_pct:
    abs: 0.3
    reason: capacity fade from integrated Q(V) curves; 0.3 percentage points is the spread between capacity metrics (end-of-charge vs. cut-off).
  cycles_approx:
    rel: 0.05
    reason: the paper prints '~1420' cycles (approximate).
  fade_rate:
    abs: 0.05
    reason: pooled slope of fade vs. cycles; 0.05 %/100 cycles is the printed precision widened by the pooling choice.
  ctrl_t_b:
    abs: 0.10
    reason: >-
      sampling-based (cross-entropy) controller on a trained surrogate: seed-to-seed spread ~0.1 K; still
      resolves the 0.27 K margin to the 40 C limit.
  ctrl_co2:
    abs: 15.0
    reason: controller-chosen ventilation; 15 ppm resolves the 105 ppm margin to 1000 ppm.
  ctrl_rmse:
    abs: 0.10
    reason: operative-temperature RMSE of a stochastic controller; 0.1 K separates pass (0.82) from fail (1.97).
  ctrl_energy:
    rel: 0.03
    reason: drive cooling energy integrates the sampled action; 3 % is the seed-to-seed spread.
  ctrl_pct:
    abs: 2.0
    reason: a ratio of two energies each within 3 %; 2 percentage points keeps '20 % saving' distinct from no saving.
  ctrl_state:
    abs: 0.25
    reason: departure pack temperature chosen by the preconditioning layer; 0.25 K is its search grid.
  robust_pct:
    abs: 5.0
    reason: with 21 cases one case is 4.8 percentage points.
  robust_t:
    abs: 0.15
    reason: mean / CI bound over 21 stochastic cases; 0.15 K is the bootstrap resampling spread.
  robust_co2:
    abs: 20.0
    reason: mean peak CO2 over 21 cases; 20 ppm is ~2 % of the limit.
  engine_count:
    compare: exact
    reason: EnergyPlus error counts are exact; any warning is a finding.
  version:
    compare: exact
    reason: the engine version; '25.2' matches any 25.2.x.
  fmu_match:
    abs: 0.10
    reason: the FMU replays the controller's strong case; same spread as the Python controller (0.1 K / 0.1 K RMSE).
  fmu_co2:
    abs: 15.0
    reason: as ctrl_co2.
  fmu_diff:
    compare: le
    reason: "'matching the Python plant to two to three decimal places': the largest FMU-vs-Python difference must not exceed 0.005."

claims:
  # ------------------------------------------------------------------ stress case
  - key: stress.t_amb_c
    quantity: stress-case ambient temperature
    locations: [abstract, Sec. 1, Sec. 4, Table 3 (tab:parameters), Fig. 2 caption, Sec. 5.3, Table 2 (tab:evidence)]
    unit: degC
    published: 40
    fmt: ".0f"
    tolerance: configured
    config: stress_case.t_amb_c
  - key: stress.g_sol_w_per_m2
    quantity: stress-case solar irradiance
    locations: [abstract, Sec. 1, Sec. 4, Table 3 (tab:parameters), Fig. 2 caption, Sec. 5.3, Table 2 (tab:evidence)]
    unit: W/m2
    published: 800
    fmt: ".0f"
    tolerance: configured
    config: stress_case.g_sol_w_per_m2
  - key: stress.event_power_w
    quantity: high-power event (traction power)
    locations: [abstract, Sec. 1, Table 3 (tab:parameters), Fig. 2 caption]
    unit: kW
    published: 150
    fmt: ".0f"
    scale: 0.001
    tolerance: configured
    config: stress_case.event_power_w
  - key: stress.p_max_w
    quantity: derated compressor electrical limit P_max(40 C)
    locations: [Sec. 1, Table 3 (tab:parameters), Fig. 2 caption]
    unit: W
    published: 1000
    fmt: ".0f"
    tolerance: configured
    why: the mechanism stage does not write stress.p_max_w yet (it is P_max(40 C) of config plant.maps, an interpolation, so it has no single config path).
  - key: stress.battery_limit_c
    quantity: battery temperature limit
    locations: [abstract, highlights, Sec. 1 (x2), Sec. 3.2, Table 3 (tab:parameters), Fig. 2 caption, Fig. 3 caption, Sec. 7]
    unit: degC
    published: 40
    fmt: ".0f"
    tolerance: configured
    config: mechanism.battery_limit_c
  - key: stress.co2_limit_ppm
    quantity: peak cabin CO2 gate
    locations: [Sec. 2.2, Table 3 (tab:parameters), Sec. 5.4]
    unit: ppm
    published: 1000
    fmt: ".0f"
    tolerance: configured
    config: mechanism.co2_limit_ppm
  # ------------------------------------------------------------------ mechanism sweep
  - key: mechanism.fresh_fraction_low
    quantity: under-ventilated fresh-air floor of the sweep
    locations: [abstract, Sec. 1, Sec. 5.1]
    unit: "1"
    published: 0.30
    fmt: ".2f"
    tolerance: configured
    config: mechanism.fresh_fractions.0
  - key: mechanism.fresh_fraction_compliant
    quantity: air-quality-compliant fresh-air floor
    locations: [abstract, Sec. 1, Sec. 5.1, Fig. 2 caption]
    unit: "1"
    published: 0.43
    fmt: ".2f"
    tolerance: configured
    config: mechanism.gain_study_fresh_fraction
  - key: mechanism.fresh_fraction_high
    quantity: highest fresh-air floor of the sweep
    locations: [Sec. 5.1]
    unit: "1"
    published: 0.80
    fmt: ".2f"
    tolerance: configured
    config: mechanism.fresh_fractions.-1
  - key: mechanism.shared.f030.co2_peak_ppm
    quantity: peak cabin CO2, shared plant, f = 0.30
    locations: [abstract, Sec. 1, Sec. 5.1]
    unit: ppm
    published: 1219
    fmt: ".0f"
    tolerance: mech_co2
  - key: mechanism.shared.f043.co2_peak_ppm
    quantity: peak cabin CO2, shared plant, f = 0.43
    locations: [abstract, Sec. 1, Sec. 5.1, Fig. 2 caption]
    unit: ppm
    published: 978
    fmt: ".0f"
    tolerance: mech_co2
  - key: mechanism.shared.f080.co2_peak_ppm
    quantity: peak cabin CO2, shared plant, f = 0.80
    locations: [Sec. 5.1]
    unit: ppm
    published: 720
    fmt: ".0f"
    tolerance: mech_co2
  - key: mechanism.shared.f030.t_b_peak_c
    quantity: peak battery temperature, shared plant, f = 0.30
    locations: [abstract, Sec. 1, Sec. 5.1]
    unit: degC
    published: 39.96
    fmt: ".2f"
    tolerance: mech_t_b
  - key: mechanism.shared.f043.t_b_peak_c
    quantity: peak battery temperature, shared plant, f = 0.43
    locations: [abstract, Sec. 1, Sec. 5.1]
    unit: degC
    published: 40.02
    fmt: ".2f"
    tolerance: mech_t_b
  - key: mechanism.shared.f080.t_b_peak_c
    quantity: peak battery temperature, shared plant, f = 0.80
    locations: [Sec. 5.1]
    unit: degC
    published: 40.18
    fmt: ".2f"
    tolerance: mech_t_b
    note: >-
      with the paper's published cell the plant gives 40.156 C, 24 mK under the paper and within issue 2's
      +-0.10 K (this row: the plant with the cell fitted to the P42A data). Over 14 mechanism calibrations (7 peak weights x 2 starts,
      scripts/calibrate_mechanism.py --peak-scale-k) none keeps every mechanism number within this report's
      tolerances in the workflow's plant: weighing the peaks more brings this peak in and takes the f = 0.80
      residual bus out (one point holds all with the published cell, by 0.2 mK). docs/plant.md,
      "Calibration"; docs/plant_studies/calibration_peak_scale.png
  - key: mechanism.shared.f030.q_bat_mean_w
    quantity: drive-mean battery cooling bus, f = 0.30
    locations: [abstract, Sec. 1, Sec. 5.1]
    unit: W
    published: 575
    fmt: ".0f"
    tolerance: mech_power
  - key: mechanism.shared.f043.q_bat_mean_w
    quantity: drive-mean battery cooling bus, f = 0.43
    locations: [abstract, Sec. 1]
    unit: W
    published: 529
    fmt: ".0f"
    tolerance: mech_power
  - key: mechanism.shared.f080.q_bat_mean_w
    quantity: drive-mean battery cooling bus, f = 0.80
    locations: [Sec. 5.1]
    unit: W
    published: 396
    fmt: ".0f"
    tolerance: mech_power
  - key: mechanism.shared.f030.q_cab_mean_w
    quantity: drive-mean cabin bus at the low end of the sweep (f = 0.30)
    locations: [Sec. 5.1]
    unit: W
    published: 1834
    fmt: ".0f"
    tolerance: mech_power
    note: the paper does not say which sweep points 'climbs from 1834 to 2287 W' refers to; read as the sweep ends f = 0.30 and 0.80 (as for 575 -> 396 W).
  - key: mechanism.shared.f080.q_cab_mean_w
    quantity: drive-mean cabin bus at the high end of the sweep (f = 0.80)
    locations: [Sec. 5.1]
    unit: W
    published: 2287
    fmt: ".0f"
    tolerance: mech_power
  - key: mechanism.shared.f030.q_residual_mean_w
    quantity: drive-mean residual bus (Q_bus - Q_cab), f = 0.30
    locations: [Sec. 5.1]
    unit: W
    published: 1566
    fmt: ".0f"
    tolerance: mech_power
  - key: mechanism.shared.f080.q_residual_mean_w
    quantity: drive-mean residual bus (Q_bus - Q_cab), f = 0.80
    locations: [Sec. 5.1]
    unit: W
    published: 1113
    fmt: ".0f"
    tolerance: mech_power
  - key: mechanism.decoupled.t_b_peak_c
    quantity: peak battery temperature of the decoupled reference (invariant in f)
    locations: [Sec. 5.1, Fig. 2 caption]
    unit: degC
    published: 30.45
    fmt: ".2f"
    tolerance: mech_spread
  - key: mechanism.gain_study.t_b_peak_min_c
    quantity: lowest peak battery temperature over +-30 % allocator gains, f = 0.43
    locations: [Sec. 5.1]
    unit: degC
    published: 40.02
    fmt: ".2f"
    tolerance: mech_spread
  - key: mechanism.gain_study.t_b_peak_max_c
    quantity: highest peak battery temperature over +-30 % allocator gains, f = 0.43
    locations: [Sec. 5.1]
    unit: degC
    published: 40.06
    fmt: ".2f"
    tolerance: mech_spread
  - key: mechanism.gain_study.scale_max
    quantity: allocator-gain perturbation (+-)
    locations: [Sec. 1, Sec. 2.1, Sec. 5.1]
    unit: "%"
    published: 30
    fmt: ".0f"
    scale: 100
    offset: -100
    tolerance: configured
  - key: plant.allocation.k_cab_w_per_k
    quantity: cabin-pull allocation gain
    locations: [Sec. 2.1]
    unit: W/K
    published: 420
    fmt: ".0f"
    tolerance: configured
    config: plant.allocation.k_cab_w_per_k
  - key: plant.allocation.k_bat_w_per_k
    quantity: battery-request allocation gain
    locations: [Sec. 2.1]
    unit: W/K
    published: 1250
    fmt: ".0f"
    tolerance: configured
    config: plant.allocation.k_bat_w_per_k
  # ------------------------------------------------------------------ controller (Table 4 ablation)
  - key: control.proposed.t_b_max_c
    quantity: peak battery temperature, proposed dual-CBF controller
    locations: [abstract, highlights, Sec. 5.2, Table 4 (tab:ablation), Sec. 7]
    unit: degC
    published: 39.73
    fmt: ".2f"
    tolerance: ctrl_t_b
  - key: control.proposed.co2_peak_ppm
    quantity: peak cabin CO2, proposed controller
    locations: [abstract, highlights, Sec. 5.2, Table 4 (tab:ablation), Sec. 7]
    unit: ppm
    published: 895
    fmt: ".0f"
    tolerance: ctrl_co2
  - key: control.proposed.t_op_rmse_c
    quantity: operative-temperature RMSE, proposed controller
    locations: [abstract, highlights, Sec. 5.2, Table 4 (tab:ablation), Sec. 7]
    unit: degC
    published: 0.82
    fmt: ".2f"
    tolerance: ctrl_rmse
  - key: control.proposed.drive_energy_kwh
    quantity: drive cooling energy, proposed controller
    locations: [Sec. 5.2, Table 4 (tab:ablation)]
    unit: kWh
    published: 0.4835
    fmt: ".4f"
    tolerance: ctrl_energy
  - key: control.comfort_cbf_only.t_b_max_c
    quantity: peak battery temperature, comfort-CBF only
    locations: [Sec. 5.2, Table 4 (tab:ablation)]
    unit: degC
    published: 40.17
    fmt: ".2f"
    tolerance: ctrl_t_b
  - key: control.comfort_cbf_only.co2_peak_ppm
    quantity: peak CO2, comfort-CBF only
    locations: [Table 4 (tab:ablation)]
    unit: ppm
    published: 895
    fmt: ".0f"
    tolerance: ctrl_co2
  - key: control.comfort_cbf_only.t_op_rmse_c
    quantity: operative RMSE, comfort-CBF only
    locations: [Table 4 (tab:ablation)]
    unit: degC
    published: 0.82
    fmt: ".2f"
    tolerance: ctrl_rmse
  - key: control.comfort_cbf_only.drive_energy_kwh
    quantity: drive cooling energy, comfort-CBF only
    locations: [Table 4 (tab:ablation)]
    unit: kWh
    published: 0.4542
    fmt: ".4f"
    tolerance: ctrl_energy
  - key: control.battery_cbf_only.t_b_max_c
    quantity: peak battery temperature, battery-CBF only
    locations: [Table 4 (tab:ablation)]
    unit: degC
    published: 39.68
    fmt: ".2f"
    tolerance: ctrl_t_b
  - key: control.battery_cbf_only.co2_peak_ppm
    quantity: peak CO2, battery-CBF only
    locations: [Table 4 (tab:ablation)]
    unit: ppm
    published: 895
    fmt: ".0f"
    tolerance: ctrl_co2
  - key: control.battery_cbf_only.t_op_rmse_c
    quantity: operative RMSE, battery-CBF only
    locations: [Sec. 5.2, Table 4 (tab:ablation)]
    unit: degC
    published: 1.97
    fmt: ".2f"
    tolerance: ctrl_rmse
  - key: control.battery_cbf_only.drive_energy_kwh
    quantity: drive cooling energy, battery-CBF only
    locations: [Table 4 (tab:ablation)]
    unit: kWh
    published: 0.4508
    fmt: ".4f"
    tolerance: ctrl_energy
  - key: control.no_cbf.t_b_max_c
    quantity: peak battery temperature, no CBF projection
    locations: [Sec. 5.2, Table 4 (tab:ablation)]
    unit: degC
    published: 40.19
    fmt: ".2f"
    tolerance: ctrl_t_b
  - key: control.no_cbf.co2_peak_ppm
    quantity: peak CO2, no CBF projection
    locations: [Table 4 (tab:ablation)]
    unit: ppm
    published: 895
    fmt: ".0f"
    tolerance: ctrl_co2
  - key: control.no_cbf.t_op_rmse_c
    quantity: operative RMSE, no CBF projection
    locations: [Sec. 5.2, Table 4 (tab:ablation)]
    unit: degC
    published: 3.47
    fmt: ".2f"
    tolerance: ctrl_rmse
  - key: control.no_cbf.drive_energy_kwh
    quantity: drive cooling energy, no CBF projection
    locations: [Table 4 (tab:ablation)]
    unit: kWh
    published: 0.3958
    fmt: ".4f"
    tolerance: ctrl_energy
  - key: control.low_fresh_floor.t_b_max_c
    quantity: peak battery temperature, low fresh-air floor
    locations: [Table 4 (tab:ablation)]
    unit: degC
    published: 39.59
    fmt: ".2f"
    tolerance: ctrl_t_b
  - key: control.low_fresh_floor.co2_peak_ppm
    quantity: peak CO2, low fresh-air floor
    locations: [Sec. 5.2, Table 4 (tab:ablation)]
    unit: ppm
    published: 1219
    fmt: ".0f"
    tolerance: ctrl_co2
  - key: control.low_fresh_floor.t_op_rmse_c
    quantity: operative RMSE, low fresh-air floor
    locations: [Table 4 (tab:ablation)]
    unit: degC
    published: 0.82
    fmt: ".2f"
    tolerance: ctrl_rmse
  - key: control.low_fresh_floor.drive_energy_kwh
    quantity: drive cooling energy, low fresh-air floor
    locations: [Table 4 (tab:ablation)]
    unit: kWh
    published: 0.4835
    fmt: ".4f"
    tolerance: ctrl_energy
  - key: control.no_departure_reserve.t_b_max_c
    quantity: peak battery temperature, no departure reserve
    locations: [Table 4 (tab:ablation)]
    unit: degC
    published: 40.65
    fmt: ".2f"
    tolerance: ctrl_t_b
  - key: control.no_departure_reserve.co2_peak_ppm
    quantity: peak CO2, no departure reserve
    locations: [Table 4 (tab:ablation)]
    unit: ppm
    published: 895
    fmt: ".0f"
    tolerance: ctrl_co2
  - key: control.no_departure_reserve.t_op_rmse_c
    quantity: operative RMSE, no departure reserve
    locations: [Table 4 (tab:ablation)]
    unit: degC
    published: 0.82
    fmt: ".2f"
    tolerance: ctrl_rmse
  - key: control.no_departure_reserve.drive_energy_kwh
    quantity: drive cooling energy, no departure reserve
    locations: [Table 4 (tab:ablation)]
    unit: kWh
    published: 0.4835
    fmt: ".4f"
    tolerance: ctrl_energy
  - key: control.fixed_max_compressor.t_b_max_c
    quantity: peak battery temperature, fixed maximum compressor
    locations: [Table 4 (tab:ablation)]
    unit: degC
    published: 39.27
    fmt: ".2f"
    tolerance: ctrl_t_b
  - key: control.fixed_max_compressor.co2_peak_ppm
    quantity: peak CO2, fixed maximum compressor
    locations: [Table 4 (tab:ablation)]
    unit: ppm
    published: 895
    fmt: ".0f"
    tolerance: ctrl_co2
  - key: control.fixed_max_compressor.t_op_rmse_c
    quantity: operative RMSE, fixed maximum compressor
    locations: [Table 4 (tab:ablation)]
    unit: degC
    published: 0.82
    fmt: ".2f"
    tolerance: ctrl_rmse
  - key: control.fixed_max_compressor.drive_energy_kwh
    quantity: drive cooling energy, fixed maximum compressor
    locations: [Sec. 5.2, Table 4 (tab:ablation)]
    unit: kWh
    published: 0.6042
    fmt: ".4f"
    tolerance: ctrl_energy
  - key: control.saving_vs_fixed_max_pct
    quantity: drive cooling energy saved vs. fixed maximum compressor
    locations: [abstract, highlights, Sec. 1, Sec. 5.2, Table 4 (tab:ablation) 'Feasible; 20.0% more energy', Sec. 7]
    unit: "%"
    published: 20.0
    fmt: ".1f"
    tolerance: ctrl_pct
    note: "1 - 0.4835/0.6042 = 20.0 % saving; Table 4's 'Feasible; 20.0% more energy' restates the saving (fixed-max uses 0.6042/0.4835 - 1 = 25.0 % more)."
  - key: control.departure_t_b0_c
    quantity: pack temperature at departure with reserve
    locations: [Sec. 3.2, Table 3 (tab:parameters)]
    unit: degC
    published: 28.5
    fmt: ".1f"
    tolerance: ctrl_state
  - key: control.no_reserve_t_b0_c
    quantity: pack temperature at departure without reserve (ablation)
    locations: [Sec. 3.2]
    unit: degC
    published: 29.5
    fmt: ".1f"
    tolerance: ctrl_state
  - key: control.cbf_battery_margin_c
    quantity: battery CBF robust margin
    locations: [Table 3 (tab:parameters)]
    unit: degC
    published: 0.25
    fmt: ".2f"
    tolerance: configured
  # ------------------------------------------------------------------ robustness (Sec. 5.4)
  - key: control.robustness.n_cases
    quantity: duty-cycle and plant-perturbation cases
    locations: [Sec. 5.4]
    unit: "1"
    published: 21
    fmt: "d"
    tolerance: configured
  - key: control.robustness.feasible_pct
    quantity: feasible fraction of robustness cases
    locations: [Sec. 5.4]
    unit: "%"
    published: 95.2
    fmt: ".1f"
    tolerance: robust_pct
  - key: control.robustness.t_op_rmse_mean_c
    quantity: mean post-settling operative RMSE
    locations: [Sec. 5.4]
    unit: degC
    published: 0.93
    fmt: ".2f"
    tolerance: robust_t
  - key: control.robustness.t_op_rmse_ci_low_c
    quantity: 95 % CI low, operative RMSE
    locations: [Sec. 5.4]
    unit: degC
    published: 0.83
    fmt: ".2f"
    tolerance: robust_t
  - key: control.robustness.t_op_rmse_ci_high_c
    quantity: 95 % CI high, operative RMSE
    locations: [Sec. 5.4]
    unit: degC
    published: 1.10
    fmt: ".2f"
    tolerance: robust_t
  - key: control.robustness.t_b_peak_mean_c
    quantity: mean peak battery temperature over cases
    locations: [Sec. 5.4]
    unit: degC
    published: 36.95
    fmt: ".2f"
    tolerance: robust_t
  - key: control.robustness.t_b_peak_ci_low_c
    quantity: 95 % CI low, peak battery temperature
    locations: [Sec. 5.4]
    unit: degC
    published: 36.26
    fmt: ".2f"
    tolerance: robust_t
  - key: control.robustness.t_b_peak_ci_high_c
    quantity: 95 % CI high, peak battery temperature
    locations: [Sec. 5.4]
    unit: degC
    published: 37.68
    fmt: ".2f"
    tolerance: robust_t
  - key: control.robustness.co2_peak_mean_ppm
    quantity: mean peak CO2 over cases
    locations: [Sec. 5.4]
    unit: ppm
    published: 853
    fmt: ".0f"
    tolerance: robust_co2
  - key: control.robustness.battery_safe_pct
    quantity: battery-safe cases ('every case stays battery-safe')
    locations: [Sec. 5.4 (in words)]
    unit: "%"
    published: 100
    fmt: ".0f"
    tolerance: robust_pct
  - key: control.robustness.co2_ok_pct
    quantity: cases below 1000 ppm ('every case ... below 1000 ppm')
    locations: [Sec. 5.4 (in words)]
    unit: "%"
    published: 100
    fmt: ".0f"
    tolerance: robust_pct
  - key: control.robustness.ci_level_pct
    quantity: confidence level of the robustness intervals
    locations: [Sec. 5.4 (x2)]
    unit: "%"
    published: 95
    fmt: ".0f"
    tolerance: configured
  - key: control.robustness.capacity_perturbation_pct
    quantity: compressor-map capacity perturbation (+-)
    locations: [Sec. 5.4]
    unit: "%"
    published: 20
    fmt: ".0f"
    tolerance: configured
  # ------------------------------------------------------------------ NASA POWER (data)
  - key: nasa.samples_total
    quantity: hourly NASA POWER samples over the four hot sites
    locations: [Sec. 4, Table 2 (tab:evidence), Sec. 5.3]
    unit: h
    published: 672
    fmt: "d"
    tolerance: data_count
  - key: nasa.n_sites
    quantity: hot sites (Phoenix, Death Valley, Kuwait City, Delhi)
    locations: [Fig. 4 caption ('four hot sites')]
    unit: "1"
    published: 4
    fmt: word
    tolerance: data_count
  - key: nasa.hours_ge_40c_total
    quantity: hours with T2M >= 40 C
    locations: [Sec. 4, Table 2 (tab:evidence), Sec. 5.3]
    unit: h
    published: 255
    fmt: "d"
    tolerance: data_count
  - key: nasa.hours_ge_40c_ge_700wm2_total
    quantity: hours jointly >= 40 C and >= 700 W/m2
    locations: [Sec. 4, Table 2 (tab:evidence), Sec. 5.3]
    unit: h
    published: 141
    fmt: "d"
    tolerance: data_count
  - key: nasa.threshold_t2m_c
    quantity: hot-hour temperature threshold
    locations: [Sec. 4 (x2), Table 2 (tab:evidence) (x2), Sec. 5.3 (x2), Fig. 4 caption]
    unit: degC
    published: 40
    fmt: ".0f"
    tolerance: configured
  - key: nasa.threshold_g_sol_w_per_m2
    quantity: high-solar threshold of the joint count
    locations: [Sec. 4, Table 2 (tab:evidence), Sec. 5.3]
    unit: W/m2
    published: 700
    fmt: ".0f"
    tolerance: configured
  - key: nasa.t2m_peak_c
    quantity: peak T2M over the four sites
    locations: [Sec. 4, Table 2 (tab:evidence), Sec. 5.3]
    unit: degC
    published: 47.5
    fmt: ".1f"
    tolerance: data_stat
  - key: nasa.g_sol_max_w_per_m2
    quantity: observed maximum all-sky surface irradiance
    locations: [Table 3 (tab:parameters)]
    unit: W/m2
    published: 1004
    fmt: ".0f"
    tolerance: data_stat
  # ------------------------------------------------------------------ KU Leuven merge (data)
  - key: kuleuven.rows
    quantity: merged one-minute telemetry rows
    locations: [Table 2 (tab:evidence), Sec. 4, Sec. 5.3]
    unit: rows
    published: 114468
    fmt: ",d"
    tolerance: data_count
  - key: kuleuven.resolution_s
    quantity: row resolution ('60-s rows', 'one-minute rows')
    locations: [Table 2 (tab:evidence)]
    unit: s
    published: 60
    fmt: "d"
    tolerance: data_count
  - key: kuleuven.sessions
    quantity: driving sessions
    locations: [Table 2 (tab:evidence), Sec. 4, Sec. 5.3]
    unit: "1"
    published: 2310
    fmt: "d"
    tolerance: data_count
  - key: kuleuven.modes
    quantity: operating modes
    locations: [Sec. 4 ('four operating modes')]
    unit: "1"
    published: 4
    fmt: word
    tolerance: data_count
  - key: kuleuven.grid_points
    quantity: NASA POWER request grid points
    locations: [Table 2 (tab:evidence), Sec. 4, Sec. 5.3]
    unit: "1"
    published: 39
    fmt: "d"
    tolerance: data_count
  - key: kuleuven.download_failures
    quantity: NASA POWER download failures ('zero')
    locations: [Table 2 (tab:evidence), Sec. 5.3]
    unit: "1"
    published: 0
    fmt: word
    tolerance: data_count
  - key: kuleuven.coverage_min
    quantity: weather-variable coverage (minimum over variables)
    locations: [Table 2 (tab:evidence), Sec. 4 and Sec. 5.3 (in words 'complete coverage')]
    unit: "1"
    published: 1.0
    fmt: ".1f"
    tolerance: data_stat
  - key: kuleuven.unresolved_rows
    quantity: rows without a weather match ('zero')
    locations: [Sec. 4]
    unit: rows
    published: 0
    fmt: word
    tolerance: data_count
  - key: kuleuven.ambient_t2m_correlation
    quantity: vehicle ambient vs. NASA T2M correlation
    locations: [Table 2 (tab:evidence), Sec. 4]
    unit: "1"
    published: 0.868
    fmt: ".3f"
    tolerance: data_stat
  - key: kuleuven.t_b_p95_c
    quantity: battery temperature 95th percentile
    locations: [Table 2 (tab:evidence)]
    unit: degC
    published: 36.7
    fmt: ".1f"
    tolerance: data_stat
  - key: text.kuleuven_manifest_version
    quantity: version label of the original author's processed manifest ('V8.5')
    locations: [Sec. 4]
    unit: label
    published: V8.5
    fmt: str
    tolerance: convention
    why: a label of the original author's private processing pipeline; this rebuild has no counterpart.
  - key: text.kuleuven_dataset_version
    quantity: KU Leuven BEV data set version ('V2')
    locations: [Sec. 4]
    unit: label
    published: V2
    fmt: str
    tolerance: convention
    why: a label naming the published data set version, not a result.
  # ------------------------------------------------------------------ GOTION (battery)
  - key: gotion.temperature_c
    quantity: GOTION cycling temperature
    locations: [abstract, Sec. 1, Sec. 4, Table 2 (tab:evidence), Sec. 5.3, Fig. 4 caption, Data availability]
    unit: degC
    published: 45
    fmt: ".0f"
    tolerance: data_count
  - key: gotion.capacity_ah
    quantity: GOTION cell nominal capacity
    locations: [Table 2 (tab:evidence)]
    unit: Ah
    published: 27
    fmt: ".0f"
    tolerance: data_count
  - key: gotion.n_cells
    quantity: GOTION cells ('three cells')
    locations: [Fig. 4 caption]
    unit: "1"
    published: 3
    fmt: word
    tolerance: data_count
  - key: gotion.n_cells
    variant: Cap
    quantity: GOTION cells ('Three cells', sentence start)
    locations: [Table 2 (tab:evidence)]
    unit: "1"
    published: 3
    fmt: Word
    tolerance: data_count
  - key: gotion.cycles
    quantity: cycles of the 45 C test ('~1420')
    locations: [Sec. 4, Table 2 (tab:evidence), Sec. 5.3, Fig. 4 caption]
    unit: cycles
    published: 1420
    fmt: ".0f"
    tolerance: cycles_approx
  - key: gotion.mean_fade_pct
    quantity: mean capacity fade
    locations: [Sec. 4, Table 2 (tab:evidence), Sec. 5.3]
    unit: "%"
    published: 22.6
    fmt: ".1f"
    tolerance: fade_pct
  - key: gotion.fade_min_pct
    quantity: lowest cell fade
    locations: [Fig. 4 caption]
    unit: "%"
    published: 21.8
    fmt: ".1f"
    tolerance: fade_pct
  - key: gotion.fade_max_pct
    quantity: highest cell fade
    locations: [Fig. 4 caption]
    unit: "%"
    published: 23.2
    fmt: ".1f"
    tolerance: fade_pct
  - key: gotion.pooled_rate_pct_per_100_cycles
    quantity: pooled fade rate
    locations: [Sec. 4, Table 2 (tab:evidence)]
    unit: "% / 100 cycles"
    published: 1.39
    fmt: ".2f"
    tolerance: fade_rate
  - key: text.fade_rate_basis_cycles
    quantity: cycle basis of the fade rate ('per 100 cycles')
    locations: [Sec. 4, Table 2 (tab:evidence)]
    unit: cycles
    published: 100
    fmt: "d"
    tolerance: convention
    why: the unit basis of the rate, a convention.
  # ------------------------------------------------------------------ P42A (battery)
  - key: p42a.temperature_c
    quantity: P42A test temperature
    locations: [abstract, Sec. 1, Sec. 2.1, Sec. 4, Table 2 (tab:evidence), Fig. 5 caption]
    unit: degC
    published: 40
    fmt: ".0f"
    tolerance: nominal_temperature
  - key: p42a.c_j_per_k
    quantity: fitted cell heat capacity
    locations: [Sec. 2.1, Table 2 (tab:evidence)]
    unit: J/K
    published: 208.6
    fmt: ".1f"
    tolerance: fit_param
  - key: p42a.c_j_per_k
    variant: Rounded
    quantity: fitted cell heat capacity (rounded in the caption)
    locations: [Fig. 5 caption]
    unit: J/K
    published: 209
    fmt: ".0f"
    tolerance: fit_param
  - key: p42a.ha_w_per_k
    quantity: fitted cell heat-transfer conductance
    locations: [Sec. 2.1, Table 2 (tab:evidence)]
    unit: W/K
    published: 0.194
    fmt: ".3f"
    tolerance: fit_param
  - key: p42a.ha_w_per_k
    variant: Rounded
    quantity: fitted cell heat-transfer conductance (rounded in the caption)
    locations: [Fig. 5 caption]
    unit: W/K
    published: 0.19
    fmt: ".2f"
    tolerance: fit_param
  - key: p42a.r0_mohm
    quantity: fitted cell internal resistance
    locations: [Sec. 2.1, Table 2 (tab:evidence), Fig. 5 caption]
    unit: mOhm
    published: 21.1
    fmt: ".1f"
    tolerance: fit_param
  - key: p42a.rmse_c
    quantity: temperature RMSE of the fit
    locations: [Sec. 2.1, Table 2 (tab:evidence), Sec. 5.3, Fig. 5 caption]
    unit: degC
    published: 0.23
    fmt: ".2f"
    tolerance: fit_rmse
  # ------------------------------------------------------------------ EnergyPlus
  - key: energyplus.version
    quantity: EnergyPlus version
    locations: [Table 2 (tab:evidence)]
    unit: version
    published: "25.2"
    fmt: str
    tolerance: version
  - key: energyplus.hot_soak_c
    quantity: hot-soak initial cabin temperature
    locations: [Table 2 (tab:evidence)]
    unit: degC
    published: 45
    fmt: ".0f"
    tolerance: configured
  - key: energyplus.warnings
    quantity: EnergyPlus warnings
    locations: [Table 2 (tab:evidence), Sec. 5.3]
    unit: "1"
    published: 0
    fmt: "d"
    tolerance: engine_count
  - key: energyplus.severe
    quantity: EnergyPlus severe errors
    locations: [Table 2 (tab:evidence), Sec. 5.3]
    unit: "1"
    published: 0
    fmt: "d"
    tolerance: engine_count
  - key: energyplus.fatal
    quantity: EnergyPlus fatal errors
    locations: [Table 2 (tab:evidence), Sec. 5.3]
    unit: "1"
    published: 0
    fmt: "d"
    tolerance: engine_count
  # ------------------------------------------------------------------ FMU
  - key: fmu.n_variables
    quantity: FMU model variables
    locations: [Table 2 (tab:evidence)]
    unit: "1"
    published: 111
    fmt: "d"
    tolerance: data_count
    note: the paper's FMU came from OpenModelica; this rebuild's FMU is hand-written C (FMI 2.0), so its variable count is a design choice, not a reproduction.
  - key: fmu.t_b_peak_c
    quantity: FMU strong case, peak battery temperature
    locations: [Table 2 (tab:evidence), Sec. 5.3]
    unit: degC
    published: 38.85
    fmt: ".2f"
    tolerance: fmu_match
  - key: fmu.co2_peak_ppm
    quantity: FMU strong case, peak CO2
    locations: [Table 2 (tab:evidence), Sec. 5.3]
    unit: ppm
    published: 887
    fmt: ".0f"
    tolerance: fmu_co2
  - key: fmu.t_op_rmse_c
    quantity: FMU strong case, operative RMSE
    locations: [Table 2 (tab:evidence), Sec. 5.3]
    unit: degC
    published: 1.11
    fmt: ".2f"
    tolerance: fmu_match
  - key: fmu.max_abs_diff_t_b_c
    quantity: FMU vs. Python plant, largest battery-temperature difference ('two to three decimal places')
    locations: [Sec. 5.3 (in words)]
    unit: K
    published: 0.005
    fmt: ".3g"
    tolerance: fmu_diff
  - key: fmu.max_abs_diff_t_op_c
    quantity: FMU vs. Python plant, largest operative-temperature difference ('two to three decimal places')
    locations: [Sec. 5.3 (in words)]
    unit: K
    published: 0.005
    fmt: ".3g"
    tolerance: fmu_diff

# Configured values a statement needs that no stage writes: ledger key -> config path.
# The gather records them as `stage: config` (like the claims with `config:`).
statement_inputs:
  paper.comfort_rmse_gate_c: paper.tables.comfort_rmse_gate_c

# ---------------------------------------------------------------------------------------
# Executable prose claims (issue 12): every qualitative sentence of the paper that a number
# can decide, as a predicate over ledger values (language: ventreserve/paper/statements.py;
# dotted ledger keys, numbers, + - * /, comparisons, and/or/not, abs/min/max/all/any,
# implies(a, b)). `quote` is the sentence as printed in paper.tex, `section` where.
# The paper's "battery-safe" / "battery gate" is the 40 C hard limit of Table 4
# (control.limits.battery_gate_c); its "comfort gate" is the 1.5 K operative RMSE gate of
# Table 4 (paper.comfort_rmse_gate_c, config paper.tables); "health gate" = stress.co2_limit_ppm.
# A policy's `feasible` record is 1 when it passes all three gates in every controller seed.
statements:
  - key: statement.robustness.every_case_battery_safe
    section: "5.4 The result holds across operating variants"
    quote: "every case stays battery-safe"
    predicate: control.robustness.battery_safe_pct == 100
    means: every duty-cycle / plant-perturbation case keeps its peak battery temperature below the gate
  - key: statement.robustness.every_case_below_co2_limit
    section: "5.4 The result holds across operating variants"
    quote: "every case stays battery-safe and below 1000~ppm"
    predicate: control.robustness.co2_ok_pct == 100
    means: every robustness case keeps peak CO2 at or below the health limit
  - key: statement.robustness.compressor_map_three_classes
    section: "5.4 The result holds across operating variants"
    quote: "some cases are trivially safe, some are physically unreachable without more capacity, and a central region is restored specifically by reserve-aware control"
    predicate: >-
      control.compressor_map.n_trivially_safe >= 1 and control.compressor_map.n_unreachable_without_more_capacity >= 1
      and control.compressor_map.n_restored_by_reserve_aware_control >= 1
    means: each of the three classes of the compressor-map study holds at least one case
    note: >-
      in this plant the proposed controller passes every gate down to -20 % capacity, so no case of the paper's
      +-20 % range is unreachable; the unreachable class begins just below it (comfort fails first), measured from
      0.60 to 1.20 in docs/control_studies/capacity_reach.csv (docs/control.md, Compressor map)
  - key: statement.control.both_barriers_necessary
    section: "Highlights; 3.3 Dual control-barrier projection; 7 Conclusions"
    quote: "Both control-barrier projections are necessary; removing either violates battery safety or comfort."
    predicate: >-
      (control.comfort_cbf_only.t_b_max_c >= control.limits.battery_gate_c
       or control.comfort_cbf_only.t_op_rmse_c > paper.comfort_rmse_gate_c)
      and (control.battery_cbf_only.t_b_max_c >= control.limits.battery_gate_c
       or control.battery_cbf_only.t_op_rmse_c > paper.comfort_rmse_gate_c)
    means: each single-barrier ablation fails the battery gate or the comfort gate
    note: >-
      what decides it in this rebuild is battery-CBF-only's comfort: at the calibrated comfort price w_T the
      planner holds comfort itself and the comfort barrier hardly binds, so that row passes comfort, with each of
      ten surrogates trained with other seeds too (docs/control_studies/surrogate_seeds*.csv); no calibration
      tried gives the whole Table 4 pattern reliably (docs/control.md, Calibration;
      docs/control_studies/pattern_map*.csv)
  - key: statement.control.comfort_only_overheats_pack
    section: "5.2 Both safety barriers are necessary to resolve the conflict"
    quote: "Removing the battery barrier (comfort-CBF only) keeps the cabin comfortable but drives the pack to ..., violating safety."
    predicate: >-
      control.comfort_cbf_only.t_op_rmse_c <= paper.comfort_rmse_gate_c
      and control.comfort_cbf_only.t_b_max_c >= control.limits.battery_gate_c
    note: >-
      holds in every controller seed with the workflow's trained surrogate, by tens of mK; with ten surrogates
      trained with other seeds it holds in 94 of 100 surrogate x controller seeds (docs/control.md, Surrogate
      training seed; docs/control_studies/surrogate_seeds*.csv)
  - key: statement.control.battery_only_loses_comfort
    section: "5.2 Both safety barriers are necessary to resolve the conflict"
    quote: "Removing the comfort barrier (battery-CBF only) protects the pack but degrades comfort to ... RMSE."
    predicate: >-
      control.battery_cbf_only.t_b_max_c < control.limits.battery_gate_c
      and control.battery_cbf_only.t_op_rmse_c > paper.comfort_rmse_gate_c
    note: >-
      what decides it in this rebuild is battery-CBF-only's comfort: at the calibrated comfort price w_T the
      planner holds comfort itself and the comfort barrier hardly binds, so that row passes comfort; no
      calibration tried gives the whole Table 4 pattern reliably (docs/control.md, Calibration;
      docs/control_studies/pattern_map*.csv)
  - key: statement.control.under_ventilating_fails_health
    section: "5.2 Both safety barriers are necessary to resolve the conflict"
    quote: "Under-ventilating to save the battery (low fresh-air floor) fails the health gate at ...~ppm"
    predicate: control.low_fresh_floor.co2_peak_ppm > stress.co2_limit_ppm
  - key: statement.control.no_reserve_fails_battery_gate
    section: "3.2 Two-timescale departure reserve"
    quote: "an ablation that removes this reserve (initial pack ...) fails the battery gate outright"
    predicate: control.no_departure_reserve.t_b_max_c >= control.limits.battery_gate_c
  - key: statement.control.skipping_reserve_or_cabin_preconditioning_fails
    section: "5.2 Both safety barriers are necessary to resolve the conflict"
    quote: "skipping departure reserve or cabin preconditioning fails battery safety or comfort respectively"
    predicate: >-
      control.no_departure_reserve.t_b_max_c >= control.limits.battery_gate_c
      and control.no_cabin_preconditioning.t_op_rmse_c > paper.comfort_rmse_gate_c
    note: >-
      the paper tabulates only the first ablation (Table 4, no departure reserve); the second is its prose
      only: no_cabin_preconditioning (config control.prose_ablations) preconditions the pack as the proposed
      controller does but leaves the cabin as it soaked (results/control/prose_ablations.csv). What decides
      it here is the comfort gate's 300 s settling window: the RMSE after it passes, while counted from
      departure (control.no_cabin_preconditioning.t_op_rmse_from_departure_c) it would fail; the window is
      the one every row is judged by (docs/control.md, "Prose-only ablation")
  - key: statement.control.ablations_break_joint_feasibility
    section: "Abstract"
    quote: "ablations show that removing either barrier, under-ventilating, or removing departure reserve breaks joint feasibility"
    predicate: >-
      control.comfort_cbf_only.feasible == 0 and control.battery_cbf_only.feasible == 0
      and control.low_fresh_floor.feasible == 0 and control.no_departure_reserve.feasible == 0
    note: >-
      what decides it in this rebuild is battery-CBF-only's comfort: at the calibrated comfort price w_T the
      planner holds comfort itself and the comfort barrier hardly binds, so that row passes comfort; no
      calibration tried gives the whole Table 4 pattern reliably (docs/control.md, Calibration;
      docs/control_studies/pattern_map*.csv)
  - key: statement.control.proposed_lowest_feasible_energy
    section: "5.2 Both safety barriers are necessary to resolve the conflict; Table 4 caption"
    quote: "It is the only policy that satisfies all three physical gates with a robust battery margin and does so at the lowest feasible energy."
    predicate: >-
      control.proposed.feasible == 1
      and implies(control.fixed_max_compressor.feasible == 1, control.proposed.drive_energy_kwh < control.fixed_max_compressor.drive_energy_kwh)
      and implies(control.comfort_cbf_only.feasible == 1, control.proposed.drive_energy_kwh < control.comfort_cbf_only.drive_energy_kwh)
      and implies(control.battery_cbf_only.feasible == 1, control.proposed.drive_energy_kwh < control.battery_cbf_only.drive_energy_kwh)
      and implies(control.no_cbf.feasible == 1, control.proposed.drive_energy_kwh < control.no_cbf.drive_energy_kwh)
      and implies(control.low_fresh_floor.feasible == 1, control.proposed.drive_energy_kwh < control.low_fresh_floor.drive_energy_kwh)
      and implies(control.no_departure_reserve.feasible == 1, control.proposed.drive_energy_kwh < control.no_departure_reserve.drive_energy_kwh)
    means: the proposed policy is feasible and every other feasible policy of Table 4 uses more drive energy
    note: >-
      what decides it in this rebuild is battery-CBF-only's energy: where the comfort barrier hardly acts, that
      run is about the proposed run, so the two energies differ by seed noise (ledger note of
      control.battery_cbf_only.drive_energy_kwh; docs/control.md, "What Table 4's energy column says")
  - key: statement.control.proposed_robust_battery_margin
    section: "5.2 Both safety barriers are necessary to resolve the conflict"
    quote: "satisfies all three physical gates with a robust battery margin"
    predicate: control.proposed.t_b_max_c <= control.limits.battery_gate_c - control.cbf_battery_margin_c + 0.005
    means: >-
      the proposed pack peak stays below the gate by at least the CBF robust margin, at the
      paper's printed precision (0.01 K, so + 0.005 K): the battery barrier holds the peak at
      39.750 K +/- 2e-5 K across seeds (the surrogate's one-step error), which a strict
      float comparison would call a violation
  - key: statement.control.fixed_max_feasible_by_brute_force
    section: "5.2 Both safety barriers are necessary to resolve the conflict; 1 Introduction"
    quote: "Fixed maximum-compressor operation is feasible only by brute force ... the proposed controller matches its feasibility class while cutting drive cooling energy"
    predicate: >-
      control.fixed_max_compressor.feasible == 1 and control.proposed.feasible == 1
      and control.saving_vs_fixed_max_pct > 0
  - key: statement.mechanism.decoupled_peak_invariant_in_f
    section: "5.1 Air-quality ventilation removes battery thermal-safety reserve; Fig. 2 caption"
    quote: "changing the fresh-air floor improves CO2 but leaves peak battery temperature invariant"
    predicate: mechanism.decoupled.t_b_peak_spread_c <= 0.01
    means: the decoupled plant's peak battery temperature changes by at most the printed precision (0.01 K) across the fresh-air sweep
  - key: statement.mechanism.f030_under_ventilated_below_limit
    section: "5.1 Air-quality ventilation removes battery thermal-safety reserve"
    quote: "At fresh fraction 0.30 the cabin is under-ventilated (... an air-quality failure) and the pack sits just under the limit"
    predicate: >-
      mechanism.shared.f030.co2_peak_ppm > stress.co2_limit_ppm
      and stress.battery_limit_c - 0.5 < mechanism.shared.f030.t_b_peak_c < stress.battery_limit_c
    means: "'just under' read as within 0.5 K below the limit (the paper's margin is 0.04 K)"
  - key: statement.mechanism.compliant_floor_crosses_limit
    section: "Abstract; 5.1 Air-quality ventilation removes battery thermal-safety reserve"
    quote: "Raising the floor to 0.43 brings CO2 into compliance ... but carries the same event to ...---a clean crossing of the safety boundary"
    predicate: >-
      mechanism.shared.f043.co2_peak_ppm <= stress.co2_limit_ppm
      and mechanism.shared.f043.t_b_peak_c > stress.battery_limit_c
      and mechanism.shared.f030.t_b_peak_c < stress.battery_limit_c
  - key: statement.mechanism.crossing_between_the_two_floors
    section: "5.1 Air-quality ventilation removes battery thermal-safety reserve"
    quote: "the pack sits just under the limit at ... Raising the floor to 0.43 ... carries the same event to ...---a clean crossing of the safety boundary"
    predicate: mechanism.fresh_fraction_low < mechanism.crossing_fresh_fraction <= mechanism.fresh_fraction_compliant
    means: the fresh fraction at which the shared plant's peak crosses the limit lies between the paper's two floors (0.30, 0.43]
  - key: statement.mechanism.battery_bus_squeezed_monotonically
    section: "5.1 Air-quality ventilation removes battery thermal-safety reserve"
    quote: "the battery bus is squeezed monotonically downward"
    predicate: >-
      mechanism.shared.f030.q_bat_mean_w > mechanism.shared.f043.q_bat_mean_w > mechanism.shared.f050.q_bat_mean_w
      > mechanism.shared.f060.q_bat_mean_w > mechanism.shared.f070.q_bat_mean_w > mechanism.shared.f080.q_bat_mean_w
  - key: statement.mechanism.cabin_bus_climbs_residual_falls
    section: "5.1 Air-quality ventilation removes battery thermal-safety reserve"
    quote: "as the fresh-air floor rises, the cabin bus (fresh-air load included) climbs ..., the residual bus falls"
    predicate: >-
      mechanism.shared.f030.q_cab_mean_w < mechanism.shared.f080.q_cab_mean_w
      and mechanism.shared.f030.q_residual_mean_w > mechanism.shared.f080.q_residual_mean_w
  - key: statement.mechanism.gain_perturbation_keeps_crossing
    section: "2.1 Cooling bus and the coupling mechanism; 5.1"
    quote: "the resulting limit crossing is insensitive to +-30% perturbations of both gains"
    predicate: mechanism.gain_study.t_b_peak_min_c > stress.battery_limit_c
    means: every allocator-gain perturbation of the study still crosses the limit at the compliant floor
  - key: statement.discussion.mild_conditions_hide_the_coupling
    section: "6 Discussion"
    quote: "In mild conditions the coupling is hidden because the cooling bus carries excess capacity."
    predicate: >-
      atlas.mild.hours > 0 and atlas.mild.reserve_lost_k_max == 0 and atlas.mild.battery_short_w_max == 0
      and atlas.hours_reserve_lost_without_rationing == 0
      and atlas.onset.rationing_t_amb_min_c > atlas.mild.t_amb_max_c
    means: >-
      checked on the atlas (the stress-case event under every hour of 16 TMY3 weather years and the NASA POWER
      hot sites, docs/atlas.md): 'mild' read as an ambient at or below the cabin's comfort set-point
      (control.setpoints.t_op_set_c: outdoor air needing no cooling to reach the cabin's target); 'hidden' as no
      mild hour losing any battery reserve to the compliant floor (peak at f = 0.43 equal to the peak at f = 0.30);
      'because the bus carries excess capacity' as the bus never rationing the battery in a mild hour, and no hour
      anywhere losing reserve unless the bus rations the battery (exact tests: an unrationed battery follows the
      same arithmetic at both floors), the bus first rationing the battery above the mild threshold (and so
      somewhere: a coupling that never appears is not 'hidden')
    note: >-
      the verdict does not hang on the mild threshold: any threshold below atlas.onset.rationing_t_amb_min_c, the
      coldest hour in which the bus rations the battery, gives the same answer (results/figures/atlas_ambient.pdf)
  - key: statement.discussion.hot_conditions_let_the_floor_decide
    section: "6 Discussion"
    quote: "Under hot ambient, solar loading, compressor derating, and high battery power, the fresh-air enthalpy load grows large enough to decide whether the pack crosses a safety boundary."
    predicate: >-
      atlas.hours_erosion_decides_total > 0 and atlas.erosion_decides.t_amb_min_c > atlas.mild.t_amb_max_c
    means: >-
      some atlas hours exist in which the compliant floor carries the stress-case event over 40 C and the low
      floor does not (the atlas runs the 150 kW event with the compressor flat out, derated by each hour's
      ambient), all of them hotter than any mild hour
    note: >-
      whether strong sun is needed too is not part of the check: atlas.erosion_decides.g_cab_min_w_per_m2 is the
      least cabin irradiance of such an hour (results/figures/atlas_ambient.pdf, docs/atlas.md)
  - key: statement.discussion.variants_shift_boundary_not_chain
    section: "6 Discussion"
    quote: "vehicle-specific compressor maps, loop architectures, cell chemistries, cabin volumes, and occupancy schedules shift the numerical boundary but not the causal chain from fresh-air load to battery reserve loss"
    predicate: >-
      variants.n >= 2 and variants.n_chain_holds == variants.n
      and 0 < variants.n_over_limit_at_compliance < variants.n
    means: >-
      checked on plant variants of the stress case (config mechanism_variants: compressor map +-20 %, allocator
      gains +-30 %, pack heat capacity and resistance +-20 %, cabin volume +-20 %, 1 and 4 occupants; the paper
      gives no ranges): 'the causal chain' read as more fresh air giving a larger cabin bus, a smaller battery bus
      and a hotter pack at every step of a 0.02 fresh-fraction grid, in every variant; 'shift the numerical
      boundary' as the variants disagreeing on whether their own air-quality-compliant floor carries the pack over
      40 C (some do, some do not)
    note: >-
      the compliant floor itself moves with occupancy (variants.compliance_fresh_fraction_min .. _max), and the
      crossing fraction inside the grid spans variants.crossing_fresh_fraction_min .. _max
      (results/mechanism/variants.csv, results/figures/mechanism_variants.pdf, docs/plant.md)
  - key: statement.nasa.stress_corner_recurrent
    section: "4 Data, scenario, and validation chain"
    quote: "so the ... corner is a recurrent and conservative regime"
    predicate: nasa.hours_ge_40c_ge_700wm2_total >= nasa.n_sites and nasa.t2m_peak_c >= stress.t_amb_c
    means: "'recurrent' read as at least one joint hot-and-sunny hour per site on average; 'conservative' as the observed peak reaching the stress ambient"
  - key: statement.energyplus.clean_run
    section: "5.3 Real-data and cross-tool anchors confirm the regime"
    quote: "The EnergyPlus hot-soak cabin case runs with ... severe errors, and ... fatal errors"
    predicate: energyplus.severe == 0 and energyplus.fatal == 0
  - key: statement.energyplus.precondition_time_plausible
    section: "5.3 Real-data and cross-tool anchors confirm the regime"
    quote: "yields a physically plausible preconditioning time at ... ambient and ... solar"
    predicate: >-
      60 <= energyplus.precondition_time_s <= 1800
      and 0.5 <= energyplus.precondition_time_ratio <= 2
    means: >-
      'physically plausible' read as: between one minute and half an hour (what grid-connected
      pre-conditioning before a trip takes), and within a factor two of the compact plant's own
      cool-down time (an independent engine agrees on the order of magnitude)
  - key: statement.fmu.matches_python_plant
    section: "5.3 Real-data and cross-tool anchors confirm the regime"
    quote: "matching the Python plant to two to three decimal places"
    predicate: fmu.max_abs_diff_t_b_c <= 0.005 and fmu.max_abs_diff_t_op_c <= 0.005
    means: the FMU replay and the Python plant differ by at most half a unit in the second decimal
  - key: statement.control.saving_and_both_barriers_at_one_price
    section: "Abstract; 5.2 Both safety barriers are necessary to resolve the conflict"
    quote: "uses 20.0% less drive cooling energy than fixed maximum-compressor operation, while ablations show that removing either barrier ... breaks joint feasibility"
    predicate: >-
      any([(18 <= 100 * (1 - control.wb_sweep.proposed.w_b_0.drive_energy_kwh / control.fixed_max_compressor.drive_energy_kwh) <= 22
         and control.wb_sweep.comfort_cbf_only.w_b_0.t_b_max_c > control.limits.battery_gate_c),
        (18 <= 100 * (1 - control.wb_sweep.proposed.w_b_0p03.drive_energy_kwh / control.fixed_max_compressor.drive_energy_kwh) <= 22
         and control.wb_sweep.comfort_cbf_only.w_b_0p03.t_b_max_c > control.limits.battery_gate_c),
        (18 <= 100 * (1 - control.wb_sweep.proposed.w_b_0p06.drive_energy_kwh / control.fixed_max_compressor.drive_energy_kwh) <= 22
         and control.wb_sweep.comfort_cbf_only.w_b_0p06.t_b_max_c > control.limits.battery_gate_c),
        (18 <= 100 * (1 - control.wb_sweep.proposed.w_b_0p1.drive_energy_kwh / control.fixed_max_compressor.drive_energy_kwh) <= 22
         and control.wb_sweep.comfort_cbf_only.w_b_0p1.t_b_max_c > control.limits.battery_gate_c),
        (18 <= 100 * (1 - control.wb_sweep.proposed.w_b_0p15.drive_energy_kwh / control.fixed_max_compressor.drive_energy_kwh) <= 22
         and control.wb_sweep.comfort_cbf_only.w_b_0p15.t_b_max_c > control.limits.battery_gate_c),
        (18 <= 100 * (1 - control.wb_sweep.proposed.w_b_0p3.drive_energy_kwh / control.fixed_max_compressor.drive_energy_kwh) <= 22
         and control.wb_sweep.comfort_cbf_only.w_b_0p3.t_b_max_c > control.limits.battery_gate_c),
        (18 <= 100 * (1 - control.wb_sweep.proposed.w_b_1.drive_energy_kwh / control.fixed_max_compressor.drive_energy_kwh) <= 22
         and control.wb_sweep.comfort_cbf_only.w_b_1.t_b_max_c > control.limits.battery_gate_c)])
    means: >-
      at one and the same battery-reserve price w_B of Eq. 8 (the control.wb_sweep grid), the
      proposed controller saves 20 +/- 2 % against fixed maximum compressor AND the
      comfort-CBF-only ablation exceeds the battery gate; the sweep is drawn in
      results/figures/wb_sweep.pdf (issue 10 item 7)
    note: >-
      the same with each of ten surrogates trained with other seeds: at w_B 0.3, the one grid price with a
      saving of 18-22 % (21.2-21.9 %), comfort-CBF-only peaks at 39.26-39.28 C, below the gate
      (docs/control_studies/surrogate_seeds_wb_sweep.csv; docs/control.md, Surrogate training seed)
