blocksim: 1
description: >
  Road-load energy of the thesis vehicle (Table 3.1) over the WLTC class 3b cycle.
  Tractive force F = m·dv/dt + m·g·C_r·sign(v) + ½·ρ·C_d·A·v², wheel power P = F·v,
  traction energy ∫max(P, 0) dt and recoverable braking energy ∫min(P, 0) dt.
  dv/dt comes from a filtered derivative s/(τ·s + 1) of the piecewise-linear cycle.
parameters:
  m: 1745.0       # kg, unladen mass
  C_r: 0.009      # rolling resistance coefficient
  C_d: 0.3        # aerodynamic drag coefficient
  A: 2.168        # m², frontal area
  rho: 1.2        # kg/m³, air density
  g: 9.81         # m/s²
  tau_d: 0.05     # s, derivative filter time constant
blocks:
  cycle:     {type: sources.table, params: {cycle: wltc_class3b}}
  accel:     {type: linear.transfer_function, params: {num: [1.0, 0.0], den: [tau_d, 1.0]}}
  inertia:   {type: math.gain, params: {k: m}}
  direction: {type: math.sign}
  rolling:   {type: math.gain, params: {k: "m*g*C_r"}}
  v_squared: {type: math.product, params: {ops: "**"}}
  aero:      {type: math.gain, params: {k: "0.5*rho*C_d*A"}}
  force:     {type: math.sum, params: {signs: "+++"}}
  power:     {type: math.product, params: {ops: "**"}}
  traction:  {type: math.saturation, params: {lower: 0.0, upper: 1.0e9}}
  braking:   {type: math.saturation, params: {lower: -1.0e9, upper: 0.0}}
  to_kwh:    {type: math.gain, params: {k: [2.7777777777777776e-07, 2.7777777777777776e-07]}}
  energy:    {type: linear.integrator}
  both:      {type: routing.mux, params: {inputs: 2}}
  distance:  {type: linear.integrator}
connections:
  - cycle.y -> accel.u, direction.u, v_squared.u1, v_squared.u2, power.u2, distance.u
  - accel.y -> inertia.u
  - inertia.y -> force.u1
  - direction.y -> rolling.u
  - rolling.y -> force.u2
  - v_squared.y -> aero.u
  - aero.y -> force.u3
  - force.y -> power.u1
  - power.y -> traction.u, braking.u
  - traction.y -> both.u1
  - braking.y -> both.u2
  - both.y -> to_kwh.u
  - to_kwh.y -> energy.u
solver: {method: rk4, step: 0.05, t_end: 1800.0}
log:
  interval: 0.5
  signals: [cycle.y, force.y, power.y, energy.y, distance.y]
plot:
  title: Thesis vehicle (Table 3.1) on WLTC class 3b — road load at the wheels
  panels:
    - {signals: [cycle.y], ylabel: "speed (m/s)"}
    - {signals: [power.y], ylabel: "wheel power (W)"}
    - {signals: [energy.y], ylabel: "energy (kWh): traction, braking"}
