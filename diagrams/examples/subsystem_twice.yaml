blocksim: 1
description: >
  One subsystem file, two instances with different parameters (like a left and a right
  drive): both current loops follow the same 100 A step; the slower one has α = 500 rad/s.
blocks:
  reference: {type: sources.step, params: {t_step: 1.0e-3, initial: 0.0, final: 100.0}}
  fast: {subsystem: ../subsystems/rl_current_loop.yaml}
  slow: {subsystem: ../subsystems/rl_current_loop.yaml, params: {alpha: 500.0, L: 0.46e-3}}
connections:
  - reference.y -> fast.i_ref, slow.i_ref
solver: {method: rk4, step: 62.5e-6, t_end: 0.01}
log:
  signals: [reference.y, fast.i, slow.i, fast.u, slow.u]
plot:
  title: Two instances of subsystems/rl_current_loop.yaml
  panels:
    - {signals: [reference.y, fast.i, slow.i], ylabel: "current (A)"}
    - {signals: [fast.u, slow.u], ylabel: "voltage (V)"}
