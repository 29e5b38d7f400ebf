blocksim: 1
description: >
  Thesis case 3 (section 5.3, Figs 5.5-5.6): the aggressive, normal and defensive
  drivers (diagrams/params/drivers/) on road model 1 (the constructed 2.2 km lap,
  diagrams/params/roads/lap_2200m.csv), distance-based mission, maximum speed 150 km/h,
  each in a detailed vehicle whose rear wheels are turned by two thermal drives (torque
  closed loop; diagrams/subsystems/thermal_drive.yaml: 7-node PMSM and inverter LPTNs,
  winding at 65 degC and junction at 25 degC at the start, as in case 2). 1650 s: ten
  laps of the slowest (defensive) driver, 15 of the aggressive one, so that the
  machine's thermal time constant of minutes shows (docs/case3.md). Signals cross each
  car's boundary every 1 ms (Jacobi), and each car is integrated with rk4 at that 1 ms
  step, the drives at 62.5 us. Stiff 360 V DC links (docs/case1.md).
include:
  - ../params/machine_ref.yaml
  - ../params/vehicle_ref.yaml
parameters:
  k_g: 7.0                       # 1, gear ratio (Table 3.1)
  J_drive: "J_m + J_w/k_g**2"    # kg*m^2, motor and its wheel on the motor shaft
  tau_mean: 30.0                 # s, low-pass of the losses drawn in the thermal figure
blocks:
  zero: {type: sources.constant, params: {value: 0.0}}
  clock: {type: sources.clock}
  aggressive:
    subsystem: ../subsystems/vehicle_detailed.yaml
    params: {mission: 0, driver_road.style: aggressive, k_g: k_g, rear_torque: 1,
             chassis.wheel_rl.speed: external, chassis.wheel_rr.speed: external,
             chassis.J_rear: "J_drive*k_g**2"}
  agg_rl: {subsystem: ../subsystems/thermal_drive.yaml, params: {k_g: k_g, J_total: J_drive, dc_link.ideal: true}}
  agg_rr: {subsystem: ../subsystems/thermal_drive.yaml, params: {k_g: k_g, J_total: J_drive, dc_link.ideal: true}}
  agg_Tw_rl: {type: math.gain, params: {k: k_g}}
  agg_Tw_rr: {type: math.gain, params: {k: k_g}}
  agg_losses: {type: routing.mux, params: {inputs: 2}}
  agg_mean: {type: linear.first_order, params: {tau: tau_mean}}  # [copper, inverter] losses, low-passed for the figure
  normal:
    subsystem: ../subsystems/vehicle_detailed.yaml
    params: {mission: 0, driver_road.style: normal, k_g: k_g, rear_torque: 1,
             chassis.wheel_rl.speed: external, chassis.wheel_rr.speed: external,
             chassis.J_rear: "J_drive*k_g**2"}
  nor_rl: {subsystem: ../subsystems/thermal_drive.yaml, params: {k_g: k_g, J_total: J_drive, dc_link.ideal: true}}
  nor_rr: {subsystem: ../subsystems/thermal_drive.yaml, params: {k_g: k_g, J_total: J_drive, dc_link.ideal: true}}
  nor_Tw_rl: {type: math.gain, params: {k: k_g}}
  nor_Tw_rr: {type: math.gain, params: {k: k_g}}
  nor_losses: {type: routing.mux, params: {inputs: 2}}
  nor_mean: {type: linear.first_order, params: {tau: tau_mean}}  # [copper, inverter] losses, low-passed for the figure
  defensive:
    subsystem: ../subsystems/vehicle_detailed.yaml
    params: {mission: 0, driver_road.style: defensive, k_g: k_g, rear_torque: 1,
             chassis.wheel_rl.speed: external, chassis.wheel_rr.speed: external,
             chassis.J_rear: "J_drive*k_g**2"}
  def_rl: {subsystem: ../subsystems/thermal_drive.yaml, params: {k_g: k_g, J_total: J_drive, dc_link.ideal: true}}
  def_rr: {subsystem: ../subsystems/thermal_drive.yaml, params: {k_g: k_g, J_total: J_drive, dc_link.ideal: true}}
  def_Tw_rl: {type: math.gain, params: {k: k_g}}
  def_Tw_rr: {type: math.gain, params: {k: k_g}}
  def_losses: {type: routing.mux, params: {inputs: 2}}
  def_mean: {type: linear.first_order, params: {tau: tau_mean}}  # [copper, inverter] losses, low-passed for the figure
connections:
  - zero.y -> aggressive.T_req_rl, aggressive.T_req_rr, agg_rl.w_ref, agg_rr.w_ref
  - aggressive.T_ref_rl -> agg_rl.T_ref
  - aggressive.T_ref_rr -> agg_rr.T_ref
  - aggressive.T_w_rl -> agg_rl.T_w
  - aggressive.T_w_rr -> agg_rr.T_w
  - agg_rl.w_w -> aggressive.w_ext_rl
  - agg_rr.w_w -> aggressive.w_ext_rr
  - agg_rl.T_e -> agg_Tw_rl.u
  - agg_rr.T_e -> agg_Tw_rr.u
  - agg_Tw_rl.y -> aggressive.T_ext_rl
  - agg_rl.P_cu -> agg_losses.u1
  - agg_rl.P_inv_loss -> agg_losses.u2
  - agg_losses.y -> agg_mean.u
  - agg_Tw_rr.y -> aggressive.T_ext_rr
  - zero.y -> normal.T_req_rl, normal.T_req_rr, nor_rl.w_ref, nor_rr.w_ref
  - normal.T_ref_rl -> nor_rl.T_ref
  - normal.T_ref_rr -> nor_rr.T_ref
  - normal.T_w_rl -> nor_rl.T_w
  - normal.T_w_rr -> nor_rr.T_w
  - nor_rl.w_w -> normal.w_ext_rl
  - nor_rr.w_w -> normal.w_ext_rr
  - nor_rl.T_e -> nor_Tw_rl.u
  - nor_rr.T_e -> nor_Tw_rr.u
  - nor_Tw_rl.y -> normal.T_ext_rl
  - nor_rl.P_cu -> nor_losses.u1
  - nor_rl.P_inv_loss -> nor_losses.u2
  - nor_losses.y -> nor_mean.u
  - nor_Tw_rr.y -> normal.T_ext_rr
  - zero.y -> defensive.T_req_rl, defensive.T_req_rr, def_rl.w_ref, def_rr.w_ref
  - defensive.T_ref_rl -> def_rl.T_ref
  - defensive.T_ref_rr -> def_rr.T_ref
  - defensive.T_w_rl -> def_rl.T_w
  - defensive.T_w_rr -> def_rr.T_w
  - def_rl.w_w -> defensive.w_ext_rl
  - def_rr.w_w -> defensive.w_ext_rr
  - def_rl.T_e -> def_Tw_rl.u
  - def_rr.T_e -> def_Tw_rr.u
  - def_Tw_rl.y -> defensive.T_ext_rl
  - def_rl.P_cu -> def_losses.u1
  - def_rl.P_inv_loss -> def_losses.u2
  - def_losses.y -> def_mean.u
  - def_Tw_rr.y -> defensive.T_ext_rr
cosim:  # each car (as the thesis' CarMaker) exchanges with its drives every 1 ms and is integrated at that step
  - {name: vehicle_agg, blocks: [aggressive, agg_Tw_rl, agg_Tw_rr], step: 1.0e-3, side_solver: {side: inside}}
  - {name: vehicle_nor, blocks: [normal, nor_Tw_rl, nor_Tw_rr], step: 1.0e-3, side_solver: {side: inside}}
  - {name: vehicle_def, blocks: [defensive, def_Tw_rl, def_Tw_rr], step: 1.0e-3, side_solver: {side: inside}}
solver: {method: rk4, step: 62.5e-6, t_end: 1650.0}
log:
  interval: 0.05
  signals: [clock.y, aggressive.v, aggressive.x, aggressive.lap, aggressive.lap_time, aggressive.v_ref_road, normal.v, normal.x, normal.lap, normal.lap_time, normal.v_ref_road, defensive.v, defensive.x, defensive.lap, defensive.lap_time, defensive.v_ref_road,
            agg_rl.T_e, agg_rl.P_cu, agg_rl.P_fe, agg_rl.T_w, agg_rl.P_inv_loss, agg_rl.T_j, nor_rl.T_e, nor_rl.P_cu, nor_rl.P_fe, nor_rl.T_w, nor_rl.P_inv_loss, nor_rl.T_j, def_rl.T_e, def_rl.P_cu, def_rl.P_fe, def_rl.T_w, def_rl.P_inv_loss, def_rl.T_j,
            agg_mean.y, nor_mean.y, def_mean.y]
plot:
  - title: "Case 3 (like thesis Fig 5.5): first lap of the three drivers, over distance"
    file: case3_fig5_5_first_lap.png
    panels:
      - {signals: [aggressive.v, normal.v, defensive.v], x: [aggressive.x, normal.x, defensive.x],
         xlim: [0, 2200], xlabel: "distance (m)", ylabel: "vehicle speed (m/s)", labels: [aggressive, normal, defensive]}
      - {signals: [agg_rl.T_e, nor_rl.T_e, def_rl.T_e], x: [aggressive.x, normal.x, defensive.x],
         xlim: [0, 2200], xlabel: "distance (m)", ylabel: "torque T_e, rear left (N·m)", labels: [aggressive, normal, defensive]}
      - {signals: [clock.y, clock.y, clock.y], x: [aggressive.x, normal.x, defensive.x],
         xlim: [0, 2200], xlabel: "distance (m)", ylabel: "elapsed time (s)", labels: [aggressive, normal, defensive]}
  - title: "Case 3 (like thesis Fig 5.6): losses (low-pass τ = 30 s) and temperatures, rear-left drive"
    file: case3_fig5_6_thermal.png
    panels:
      - {signals: ["agg_mean.y[0]", "nor_mean.y[0]", "def_mean.y[0]"], ylabel: "copper loss, 30 s low-pass (W)", labels: [aggressive, normal, defensive]}
      - {signals: [agg_rl.T_w, nor_rl.T_w, def_rl.T_w], ylabel: "winding temperature (°C)", labels: [aggressive, normal, defensive]}
      - {signals: ["agg_mean.y[1]", "nor_mean.y[1]", "def_mean.y[1]"], ylabel: "inverter loss, 30 s low-pass (W)", labels: [aggressive, normal, defensive]}
      - {signals: [agg_rl.T_j, nor_rl.T_j, def_rl.T_j], ylabel: "junction temperature (°C)", labels: [aggressive, normal, defensive]}
