blocksim: 1
description: >-
  Machine control of the thesis' reference powertrain (Table 2.3, "Parameters of machine
  controller"). The controller blocks compute their gains from the bandwidths and the
  no-load machine parameters of machine_ref.yaml (eqs 2.16-2.18: kp = alpha*L,
  Ra = alpha*L - R, ki = alpha*(R + Ra); for the speed loop L -> J, R -> B). The published
  gains are kept here under *_table names for comparison or as explicit overrides: they
  do not follow from Table 2.1 exactly (docs/reference_machine.md). The thesis gives no
  current limit; i_max_ref is derived (not published).
parameters:
  alpha_c: 1500.0        # rad/s, bandwidth of the current controller
  alpha_s: 150.0         # rad/s, bandwidth of the speed controller
  f_ctrl: 16000          # Hz, current-control sampling = switching frequency (Table 2.2)
  Ts_speed: 62.5e-6      # s, speed-control sample period (same as the current loop)
  delay_periods: 1       # computational delay of the current loop (0 or 1 PWM period)
  B_ctrl: 0.0            # N*m*s/rad, viscous damping the speed gains assume (thesis: B = 0)
  # derived, not in the thesis: current magnitude that gives the rated 190 N*m under MTPA
  # on the constant-parameter (Table 2.1) machine; 302.6 A on the saturating reference map
  i_max_ref: 223.62      # A
  T_max_ref: 190.0       # N*m, torque limit of the speed controller (rated output torque)
  voltage_margin: 0.95   # fraction of v_dc/sqrt(3) the current references may use
  # Table 2.3 as published
  kp_d_table: 0.6843     # V/A
  kp_q_table: 1.881      # V/A
  Ra_d_table: 0.6576     # V/A
  Ra_q_table: 1.8543     # V/A
  ki_d_table: 1026.0     # V/(A*s)
  ki_q_table: 2821.0     # V/(A*s)
  kp_s_table: 1.316      # N*m*s/rad
  Ra_s_table: 0.175      # N*m*s/rad
  ki_s_table: 197.43     # N*m/rad
