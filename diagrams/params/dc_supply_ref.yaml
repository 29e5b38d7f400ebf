blocksim: 1
description: >-
  DC supply and inverter of the thesis' reference powertrain (Table 2.2). The DC-link
  voltage 360 V is used as the battery EMF E_dc (the loaded link voltage is then
  E_dc - (R_dc + R_c)*i_dc, 0.72 V lower at 360 A).
parameters:
  E_dc: 360           # V, DC link voltage U_dc (taken as battery EMF)
  R_dc: 1.0e-3        # ohm, resistance of DC battery
  L_dc: 0.5e-3        # H, inductance of DC battery
  R_esr: 0.865e-3     # ohm, ESR of DC link capacitor
  C_dc: 150.0e-6      # F, DC link capacitance
  R_c: 1.0e-3         # ohm, DC cable resistance
  f_sw: 16000         # Hz, switching frequency of inverter (six-MOSFET two-level VSC)
