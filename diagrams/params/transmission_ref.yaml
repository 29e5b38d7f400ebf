blocksim: 1
description: >-
  Transmission of the thesis' reference powertrain (§2.4, eqs 2.19-2.21): an ideal gear
  of ratio 14 between motor and wheel ("the transformed gear ratio is 14"; the DRIVEMODE
  gearbox of §1 is 14.1:1). Table 3.1 lists "gear ratio 7" for the vehicle instead - see
  docs/reference_machine.md. The thesis gives no gearbox loss and no gear inertias:
  the loss model defaults to none (k_g only) and J_gears_ref to zero. J_w is the wheel
  inertia of Table 3.1 (printed "kg/m^2", read as kg*m^2).
parameters:
  k_g: 14.0             # 1, overall gear ratio motor speed / wheel speed
  J_w: 2.673            # kg*m^2, wheel inertia (Table 3.1)
  J_g_ref: 0.0          # kg*m^2, gear inertia reflected to the motor (not published)
  # J'_w = J_w/k_g^2 (eq 2.20) and J = J_m + J'_g + J'_w (eq 2.12), with J_m = 0.018
  J_w_ref: "J_w/k_g**2"                 # kg*m^2, = 0.01364
