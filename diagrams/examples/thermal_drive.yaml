blocksim: 1
description: >
  One thermal drive (diagrams/subsystems/thermal_drive.yaml) at 150 N·m and a constant
  3000 rpm (a large inertia holds the speed): copper, iron and inverter losses heat the
  7-node machine network and the inverter network; the winding temperature feeds back
  into R_s(T) and the junction temperature into R_ds,on(T_j). In 2 s the junction
  (time constants 0.1-0.9 s) nearly settles while the winding (dominant 540 s) has only
  begun to rise — the thesis' remark that the junction "varies much faster".
parameters:
  T_ref: 150.0                 # N*m
  w_M: "3000*pi/30"            # rad/s
blocks:
  torque: {type: sources.constant, params: {value: T_ref}}
  no_load: {type: sources.constant, params: {value: 0.0}}
  no_speed: {type: sources.constant, params: {value: 0.0}}
  drive:
    subsystem: ../subsystems/thermal_drive.yaml
    params: {k_g: 1.0, J_total: 1.0e7, rotor.w0: w_M, dc_link.ideal: true}
connections:
  - torque.y -> drive.T_ref
  - no_load.y -> drive.T_w
  - no_speed.y -> drive.w_ref
solver: {method: rk4, step: 62.5e-6, t_end: 2.0}
log:
  interval: 1.0e-3
  signals: [drive.T_e, drive.P_cu, drive.P_fe, drive.P_inv_loss, drive.T_w, drive.T_j,
            drive.T_inverter, drive.T_machine]
plot:
  title: Thermal drive at 150 N·m, 3000 rpm
  panels:
    - {signals: [drive.T_e], ylabel: "torque (N·m)"}
    - {signals: [drive.P_cu, drive.P_fe, drive.P_inv_loss], ylabel: "losses (W)"}
    - {signals: [drive.T_inverter], ylabel: "inverter: T_j, case, sink (°C)"}
    - {signals: [drive.T_w], ylabel: "winding (°C)"}
