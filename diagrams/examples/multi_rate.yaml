blocksim: 1
description: >
  Three rates in one diagram: a 1 ms outer loop (zero-order hold of a sine reference),
  a 62.5 µs current PI, and the continuous RL plant integrated by rk4 at 15.625 µs.
  The inner PI is hit exactly 16 times per outer sample; values cross rates by ZOH.
parameters:
  R: 0.0267
  L: 1.3e-3
  alpha: 1500.0
blocks:
  setpoint: {type: sources.sine, params: {amplitude: 50.0, frequency: 20.0, bias: 50.0}}
  outer: {type: discrete.zoh, params: {Ts: 1.0e-3}}
  error: {type: math.sum, params: {signs: "+-"}}
  pi: {type: discrete.pi, params: {Ts: 62.5e-6, kp: "alpha*L", ki: "alpha*R"}}
  plant: {type: linear.transfer_function, params: {num: [1.0], den: [L, R]}}
connections:
  - setpoint.y -> outer.u
  - outer.y -> error.u1
  - plant.y -> error.u2
  - error.y -> pi.e
  - pi.y -> plant.u
solver: {method: rk4, step: 15.625e-6, t_end: 0.1}
log:
  interval: 15.625e-6
  signals: [setpoint.y, outer.y, plant.y, pi.y]
plot:
  title: "Multi-rate: 1 ms reference hold, 62.5 µs PI, continuous plant"
  panels:
    - {signals: [setpoint.y, outer.y, plant.y], ylabel: "current (A)"}
    - {signals: [pi.y], ylabel: "voltage (V)"}
