blocksim: 1
description: >
  Current loop of one RL winding: L·di/dt = u − R·i with a discrete PI at Ts.
  Gains by the thesis rule (eqs 2.16–2.18 without active damping): kp = α·L, ki = α·R,
  so the closed loop is first order with bandwidth α. Used twice by
  examples/subsystem_twice.yaml.
parameters:
  R: 0.0267       # ohm
  L: 1.3e-3       # H
  alpha: 1500.0   # rad/s
  Ts: 62.5e-6     # s
  u_max: 207.8    # V (360 V / √3)
blocks:
  error: {type: math.sum, params: {signs: "+-"}}
  pi:
    type: discrete.pi
    params: {Ts: Ts, kp: "alpha*L", ki: "alpha*R", lower: "-u_max", upper: u_max}
  back_emf: {type: math.sum, params: {signs: "+-"}}
  resistance: {type: math.gain, params: {k: R}}
  winding: {type: linear.integrator, params: {x0: 0.0}}
  inv_L: {type: math.gain, params: {k: "1/L"}}
connections:
  - error.y -> pi.e
  - pi.y -> back_emf.u1
  - resistance.y -> back_emf.u2
  - back_emf.y -> inv_L.u
  - inv_L.y -> winding.u
  - winding.y -> resistance.u, error.u2
inports:
  i_ref: [error.u1]
outports:
  i: winding.y
  u: pi.y
