blocksim: 1
description: >-
  Thermal data of the thesis' six-MOSFET inverter for thermal.inverter_lptn: Table 2.6
  (case-sink, sink-ambient, sink capacitance), the ambient/coolant temperature of the
  thesis, and the case capacitance the thesis does not give (ASSUMED, docs/thermal.md).
  The junction-case data come from the device file (block parameter
  `device: sic_mosfet_cab450m12xm3.yaml`).
parameters:
  R_sa: 0.0073       # K/W, thermal resistance sink-ambient (Table 2.6)
  R_cs: 0.0043       # K/W, thermal resistance case-sink (Table 2.6)
  C_sink: 1238       # J/K, thermal capacitance of sink (Table 2.6)
  T_amb: 25          # degC, inverter coolant (thesis, case 2)
  n_sw: 6            # MOSFETs Q1..Q6, equal loss sharing
  # ASSUMED: the case node is the copper baseplates of three XM3 half-bridge modules,
  # 80 mm x 53 mm x 3 mm each: 3 * 8930 kg/m^3 * 385 J/kg/K * 1.272e-5 m^3 = 131 J/K.
  C_case: 131
