blocksim: 1
description: >-
  Wolfspeed CAB450M12XM3, 1200 V / 450 A all-SiC conduction-optimised half-bridge module
  (XM3 package, third-generation SiC MOSFETs), datasheet Rev. A, 2019-06-01. Values per
  switch position (one MOSFET with its body diode). See the comments for the source and
  the confidence of each value; values marked ASSUMED or SECONDARY are to be checked
  against the datasheet PDF before they are used for a design decision.
# Six of these switch positions (three modules) form the thesis' two-level, six-MOSFET
# inverter (Table 2.2). The inverter blocks load this file through their `device` parameter
# (blocksim.blocks.electrical.device_losses.load_device); a diagram may also `include:` it
# to use the names below (the thermal library reads R_th_jc, zth_jc_R, zth_jc_tau).
parameters:
  # --- ratings and gate drive (datasheet page 1, "Key Parameters") -----------------------
  V_ds_max: 1200          # V, drain-source voltage rating
  I_ds_rated: 450         # A, DC continuous drain current, T_C = 25 degC, V_GS = 15 V
  T_j_max: 175            # degC, maximum virtual junction temperature under switching
  V_gs_on: 15             # V, recommended static on-state gate voltage
  V_gs_off: -4            # V, recommended static off-state gate voltage

  # --- MOSFET channel, V_GS = 15 V, I_DS = 450 A ----------------------------------------
  R_ds_on_25: 2.6e-3      # ohm, typical at T_vj = 25 degC (datasheet typ.)
  R_ds_on_hot: 4.6e-3     # ohm, at T_vj = T_hot; the datasheet uses 4.6 mOhm with
                          #   R_th,jc = 0.11 K/W for its current-rating note (note 2)
  T_hot: 175              # degC, temperature of R_ds_on_hot

  # --- body diode, V_GS = -4 V (third-quadrant conduction with the channel off) ----------
  # Line fit V_F = V_F0 + r_F*I through the datasheet point V_SD = 4.7 V at 450 A, 25 degC
  # (SECONDARY: value printed in the automotive twin EAB450M12XM3, same die and package),
  # with an ASSUMED knee V_F0 = 2.9 V (SiC pn junction); r_F = (4.7 - 2.9) V / 450 A.
  V_F0: 2.9               # V, diode threshold (knee) voltage at 25 degC
  r_F: 4.0e-3             # ohm, diode slope resistance
  V_F_hot: 4.2            # V, V_SD at 450 A and T_hot (EAB450M12XM3: 4.2 V at 175 degC);
                          #   gives the temperature coefficient of V_F0 (r_F held)
  I_F_test: 450           # A, current of the V_SD points

  # --- switching energies (inductive double-pulse test) -----------------------------------
  # SECONDARY: E_on = 11.0 mJ, E_off = 10.1 mJ at V_DS = 600 V, I_DS = 450 A,
  # V_GS = -4/+15 V, T_vj = 25 degC, as tabulated from this datasheet in public loss
  # studies; E_rr from the body-diode Q_rr = 6.6 uC (600 V, 450 A, 8 A/ns, 175 degC) by
  # the approximation E_rr = Q_rr*V_test/4 (Graovac & Puerschel, Infineon AN 2006), i.e.
  # DERIVED, not a datasheet entry.
  E_on: 11.0e-3           # J
  E_off: 10.1e-3          # J
  E_rr: 0.99e-3           # J
  V_test: 600             # V, DC voltage of the switching test
  I_test: 450             # A, current of the switching test

  # --- junction-to-case thermal data, per switch position ---------------------------------
  R_th_jc: 0.11           # K/W, typical (datasheet max 0.145 K/W)
  # Foster network of Z_th,jc(t) = sum R_i*(1 - exp(-t/tau_i)). ASSUMED: the datasheet
  # gives only the curve (Fig. 17); these four terms have the shape typical of a
  # copper-baseplate module and sum to R_th_jc. Replace them by a fit to Fig. 17.
  zth_jc_R: [0.0094, 0.0333, 0.0450, 0.0223]   # K/W
  zth_jc_tau: [0.0008, 0.008, 0.045, 0.20]     # s
