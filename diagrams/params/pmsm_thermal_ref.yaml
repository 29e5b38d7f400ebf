blocksim: 1
description: >-
  Thermal data of the thesis' hairpin PMSM (65 kW, 4 pole pairs) for thermal.pmsm_lptn:
  geometry of Table 2.4, materials of Table 2.5 in SI units, and the assumptions the thesis
  leaves open (marked ASSUMED, reasoned in docs/thermal.md), plus the iron-loss data of
  eq 2.23 used with iron_loss_map_ref.csv. Use it as `data: pmsm_thermal_ref.yaml` of the
  block, or `include:` it to use the names.
parameters:
  # --- Table 2.4: physical parameters of the PMSM (m) ------------------------------------
  g_ag: 0.7e-3         # length of air gap
  l_stk: 0.120         # length of stacking
  D_so: 0.175          # outer diameter of stator
  D_si: 0.123          # inner diameter of stator
  D_ro: 0.1216         # outer diameter of rotor
  D_ri: 0.042          # inner diameter of rotor
  h_slot: 14.2e-3      # "width of slot", read as the radial slot depth (4 hairpin layers)
  b_slot: 4.3e-3       # "slot thickness", read as the tangential slot width
  w_pm: 14.0e-3        # width of PM
  t_pm: 4.1e-3         # thickness of PM
  # --- Table 2.5: materials (lambda W/m/K, rho kg/m^3 = 1000 g/cm^3, cp J/kg/K) ----------
  lambda_cu: 384
  rho_cu: 8930
  cp_cu: 385
  lambda_fe: 50
  rho_fe: 7900
  cp_fe: 466
  lambda_ins: 0.5
  rho_ins: 1200
  cp_ins: 1100
  lambda_pm: 8
  rho_pm: 7500
  cp_pm: 450
  lambda_air: 0.28     # Table 2.5 "air (40)"; dry air at 40 degC is 0.027 W/m/K (see docs)
  rho_air: 1.0         # 0.001 g/cm^3
  cp_air: 1000
  # --- ASSUMED where the thesis is silent ------------------------------------------------
  Q_s: 48              # slots: 8 poles x 3 phases x 2 slots per pole and phase
  n_pm: 16             # magnets: V-shaped pair per pole (interior PM, L_q/L_d = 2.8)
  d_pm: 1.5e-3         # m, steel bridge between magnets and rotor surface
  n_layers: 4          # hairpin layers (thesis: "four-layer winding")
  k_fill: 0.65         # copper share of the slot area (rectangular hairpins)
  t_liner: 0.3e-3      # m, slot liner (aramid/polyimide paper)
  t_enamel: 0.1e-3     # m, enamel per conductor side
  l_ew: 0.050          # m, end-winding conductor length per end (hairpin crowns, welds)
  t_frame: 8.0e-3      # m, housing wall (steel, Table 2.5)
  g_contact: 0.02e-3   # m, equivalent air gap of the shrink-fit stator-housing interface
  h_cool: 1000         # W/m^2/K, water-glycol jacket, laminar to transitional
  Nu_ag: 2             # air-gap Nusselt number, vortex-free limit (= still-air conduction)
  T_coolant: 65        # degC, fixed coolant node (thesis)
  # --- iron loss, eq 2.23 (with iron_loss_map_ref.csv) -----------------------------------
  f_base: 217.8        # Hz, base speed 65 kW / 190 N*m = 342.1 rad/s times p/(2 pi)
  k_h: 0.017           # W/(kg Hz T^2), hysteresis, 0.35 mm non-oriented steel (ASSUMED)
  k_c: 5.3e-5          # W/(kg Hz^2 T^2), classical eddy current pi^2 sigma d^2/(6 rho)
  P_fe0: 200           # W, no-load iron loss at f_base (ASSUMED, see docs/thermal.md)
  x_sat: 1.0           # saturation scale of the map: B/B_0 = tanh(x/x_sat)/tanh(1/x_sat)
