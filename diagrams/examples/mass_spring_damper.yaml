blocksim: 1
description: >
  Mass-spring-damper, free response from x0: m·x'' + c·x' + k·x = 0.
  Closed form (underdamped): x(t) = x0·e^(−ζω_n·t)·(cos ω_d·t + ζω_n/ω_d·sin ω_d·t).
parameters:
  m: 1.0          # kg
  c: 0.4          # N·s/m
  k: 4.0          # N/m
  x0: 1.0         # m
blocks:
  velocity: {type: linear.integrator, params: {x0: 0.0}}
  position: {type: linear.integrator, params: {x0: x0}}
  spring:   {type: math.gain, params: {k: "-k/m"}}
  damper:   {type: math.gain, params: {k: "-c/m"}}
  accel:    {type: math.sum, params: {signs: "++"}}
connections:
  - velocity.y -> position.u, damper.u
  - position.y -> spring.u
  - spring.y -> accel.u1
  - damper.y -> accel.u2
  - accel.y -> velocity.u
solver: {method: rk4, step: 1.0e-3, t_end: 10.0}
log:
  interval: 1.0e-2
  signals: [position.y, velocity.y]
plot:
  title: Mass-spring-damper, free response
  panels:
    - {signals: [position.y], ylabel: "x (m)"}
    - {signals: [velocity.y], ylabel: "v (m/s)"}
