"""Steady-state operating points of a drive from its blocks' kernels (build time).

The functions below call the output kernels of a drive's blocks — the current references
(``REF_KERNEL``: ``control.torque_to_current``), the machine (``MACHINE_KERNEL``: an
``electrical.pmsm_*`` model), the average inverter (``average_output``) and the gearbox
(``GEAR_KERNEL``) — with the blocks' own records. :func:`bind` attaches one drive's kernels
to them, as plain Python or compiled with numba (cached on disk: the first compilation
takes seconds, a later process loads it).

For torque T [N·m] and speed ω_M [rad/s] a point is (fields of :data:`FIELDS`):

1. T_ref with T_e(i_dq(T_ref, ω_M, v_dc)) = T: Illinois iteration on T_ref ∈ [0, ±T_sat]
   (T_sat: beyond the references' capability, so that the saturated reference gives the
   largest torque); ``BEYOND_TORQUE`` if T is out of reach; T = ±inf: the point of the
   saturated reference T_ref = ±T_sat.
2. The machine's state at i_dq (its current for the constant-parameter and apparent
   models; for the flux-map model ψ with i(ψ) = i_dq by Newton's method on the block's
   current map) and its outputs T_e, ψ_dq, P_cu, P_fe. Steady-state voltage
   v_d = R_s·i_d − ω_e·ψ_q, v_q = R_s·i_q + ω_e·ψ_d with the block's R_s(T_wind).
3. The average inverter's P_cond, P_sw averaged over an electrical period at the rotating
   v_αβ, i_αβ (``n_theta`` midpoints); ``VOLTAGE_LIMIT`` if the inverter limits v there.
4. The gearbox: T_w with T_L(ω_M, T_w) = T_e (Illinois) and its P_loss.
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import math
import os
import sys
import types
from pathlib import Path
from typing import Any

import numpy as np

from blocksim.blocks.electrical.inverter import average_output
from blocksim.blocks.electrical.pmsm import stator_resistance
from blocksim.blocks.electrical.transforms import inv_park

TWO_PI = 2.0 * math.pi
#: flux step of the finite-difference Jacobian of the flux-map machine [Wb]
H_PSI = 1e-7

#: fields of a point, in this order
FIELDS = ("T_ref", "i_d", "i_q", "psi_d", "psi_q", "v", "T_e", "P_cu", "P_fe", "P_cond",
          "P_sw", "T_w", "P_gear", "status")
F_STATUS = 13
#: status codes of a point
OK, BEYOND_TORQUE, VOLTAGE_LIMIT, NO_STATE = 0, 1, 2, 3

#: kernels of the drive, bound by :func:`bind` (each bound solver has its own globals)
REF_KERNEL: Any = None
MACHINE_KERNEL: Any = None
GEAR_KERNEL: Any = None


# ---------------------------------------------------------------------------------------
# the solver (plain functions; no allocation, numba-compatible)
#
# Compiled, every function below is a function of its own that gets the drive's records
# as all their fields (an array is about seven machine words), and numba optimises and
# emits the code of every callee again in each caller: the compile time grows with the
# call sites and the depth, not with the arithmetic. So each kernel has one call site,
# and the point's steps are written out in solve_points (docs/benchmarks.md).
# ---------------------------------------------------------------------------------------
def illinois_update(a, fa, b, fb, c, fc, side):
    """The bracket after the new point (c, fc) of an Illinois iteration: c replaces b; if
    the sign changed, b becomes the other end, else the kept end's value is halved when
    it was kept the time before too (``side`` 1). Returns (a, fa, b, fb, side)."""
    if fc * fb < 0.0:
        return b, fb, c, fc, 0
    if side == 1:
        fa *= 0.5
    return a, fa, c, fc, 1


def gear_at(pg, w, T_e, e0, u, y):
    """Wheel torque T_w with T_L(w, T_w) = T_e; y holds the gearbox outputs at it.

    From a = k_g·T_e: a bracket [a, b] by doubling steps (T_L grows with T_w, at most 60),
    Illinois steps (at most 100), then the root again for its outputs; c is the torque
    the gearbox is called at.
    """
    a = pg.k_g * T_e
    b = a
    c = a
    fa = 0.0
    fb = 0.0
    step = 0.0
    side = 0
    n = 0
    stage = 0  # the call at: 0 a, 1 a bracket's end, 2 an Illinois step, 3 the root
    u[0] = w
    while True:
        u[1] = c
        GEAR_KERNEL(0.0, e0, e0, u, pg, y)
        if stage == 3:
            return c
        f = y[0] - T_e
        if stage == 0:
            fa = f
            if fa == 0.0:
                return a
            step = -fa * pg.k_g
            stage = 1
        elif stage == 1:
            b = c
            fb = f
            n += 1
            if fb == 0.0 or fa * fb < 0.0 or n == 60:
                stage = 2
                n = 0
            else:
                step *= 2.0
        else:
            a, fa, b, fb, side = illinois_update(a, fa, b, fb, c, f, side)
            n += 1
        if stage == 1:
            c = a + step
        elif fb == 0.0 or abs(b - a) <= 1e-13 * (abs(a) + abs(b)) or n == 100:
            stage = 3
            c = b
        else:
            c = b - fb * (b - a) / (fb - fa)


def solve_points(T_arr, w_arr, T_sat, pr, pm, flux, pi, pg, v_dc, T_wind, n_theta, x, e0,
                 u_r, y_r, u_m, y_m, u_i, y_i, u_g, y_g, res):
    """Operating points of torque T_arr[k] [N·m] at speed w_arr[k] [rad/s] into res[k, :]
    (see FIELDS and the module docstring; the scratch arrays as :func:`workspace` makes)."""
    for k in range(T_arr.shape[0]):
        T = T_arr[k]
        w = w_arr[k]
        out = res[k]
        for q in range(out.shape[0]):
            out[q] = math.nan
        sat = math.isinf(T)  # ±inf: the point of the saturated reference ±T_sat
        tol = 1e-9 * max(abs(T), 1.0) if not sat else 0.0
        # --- torque reference: Illinois on T_ref in [0, ±T_sat] --------------------------
        # T_e(T_ref) at: 0 (stage 0), ±T_sat (1), the Illinois steps (2, at most 100), the
        # root again for its outputs (3)
        a = 0.0
        b = T_sat if T >= 0.0 else -T_sat
        c = 0.0
        fa = 0.0
        fb = 0.0
        side = 0
        n = 0
        stage = 0
        status = OK
        T_e = 0.0
        while True:
            # f = T_e at the references i_dq of T_ref = c, the machine's state x at i_dq
            # (nan if none): flux = 0, x is the current; flux = 1 (flux-map model),
            # Newton's method on ψ for i(ψ) = i_dq from the last x, 60 steps of three
            # machine calls (at x, x + h·e_d, x + h·e_q) and a last check
            u_r[0] = c
            u_r[1] = w
            u_r[2] = v_dc
            REF_KERNEL(0.0, e0, e0, u_r, pr, y_r)
            i_d = y_r[0]
            i_q = y_r[1]
            u_m[0] = 0.0
            u_m[1] = 0.0
            u_m[2] = w
            u_m[3] = T_wind
            x[2] = 0.0
            if flux == 0:
                x[0] = i_d
                x[1] = i_q
            tol_i = 1e-10 * (1.0 + abs(i_d) + abs(i_q))
            f = math.nan
            r0 = r1 = a00 = a10 = 0.0
            for q in range(3 * 60 + 1):
                MACHINE_KERNEL(0.0, x, e0, u_m, pm, y_m)
                if flux == 0:
                    f = y_m[6]
                    break
                j = q % 3
                if j == 0:  # at x: the residual
                    r0 = y_m[2] - i_d
                    r1 = y_m[3] - i_q
                    if abs(r0) + abs(r1) < tol_i:
                        f = y_m[6]
                        break
                    if q == 3 * 60:
                        if abs(r0) + abs(r1) < 1e3 * tol_i:
                            f = y_m[6]
                        break
                    x[0] += H_PSI
                elif j == 1:  # at x + h·e_d
                    a00 = (y_m[2] - i_d - r0) / H_PSI
                    a10 = (y_m[3] - i_q - r1) / H_PSI
                    x[0] -= H_PSI
                    x[1] += H_PSI
                else:  # at x + h·e_q: the Newton step
                    a01 = (y_m[2] - i_d - r0) / H_PSI
                    a11 = (y_m[3] - i_q - r1) / H_PSI
                    x[1] -= H_PSI
                    det = a00 * a11 - a01 * a10
                    if det == 0.0:
                        break
                    x[0] -= (a11 * r0 - a01 * r1) / det
                    x[1] -= (a00 * r1 - a10 * r0) / det
            if stage == 3:
                T_e = f
                break
            if stage == 0:
                fa = f - T
                stage = 1
                c = b
                continue
            if stage == 1:
                fb = f - T
                if math.isnan(fa) or (math.isnan(fb) and not sat):
                    status = NO_STATE
                    break
                if sat:
                    fb = 0.0
                elif abs(fa) <= tol:
                    b = 0.0
                    fb = fa
                elif fa * fb > 0.0 and abs(fb) > tol:
                    status = BEYOND_TORQUE
                    break
            else:
                fc = f - T
                if math.isnan(fc):
                    status = NO_STATE
                    break
                a, fa, b, fb, side = illinois_update(a, fa, b, fb, c, fc, side)
                n += 1
            if n == 100 or abs(fb) <= tol or abs(b - a) <= 1e-13 * T_sat:
                stage = 3
                c = b
            else:
                stage = 2
                c = b - fb * (b - a) / (fb - fa)
        if status != OK:
            out[F_STATUS] = status
            continue
        i_d = y_r[0]
        i_q = y_r[1]
        R = stator_resistance(u_m, pm)
        w_e = pm.p * w
        v_d = R * i_d - w_e * y_m[5]
        v_q = R * i_q + w_e * y_m[4]
        out[0] = b
        out[1] = i_d
        out[2] = i_q
        out[3] = y_m[4]
        out[4] = y_m[5]
        out[5] = math.sqrt(v_d * v_d + v_q * v_q)
        out[6] = T_e
        out[7] = y_m[8]
        out[8] = y_m[9]
        # --- inverter: mean over an electrical period -------------------------------------
        p_cond = 0.0
        p_sw = 0.0
        limited = False
        for q in range(n_theta):
            th = TWO_PI * (q + 0.5) / n_theta
            va, vb = inv_park(v_d, v_q, th)
            ia, ib = inv_park(i_d, i_q, th)
            u_i[0] = va
            u_i[1] = vb
            u_i[2] = v_dc
            u_i[3] = ia
            u_i[4] = ib
            average_output(0.0, e0, e0, u_i, pi, y_i)
            if abs(y_i[0] - va) + abs(y_i[1] - vb) > 1e-9 * (abs(va) + abs(vb)):
                limited = True
            p_cond += y_i[4]
            p_sw += y_i[5]
        out[9] = p_cond / n_theta
        out[10] = p_sw / n_theta
        # --- gearbox -----------------------------------------------------------------------
        out[11] = gear_at(pg, w, T_e, e0, u_g, y_g)
        out[12] = y_g[2]
        out[F_STATUS] = VOLTAGE_LIMIT if limited else OK


SOLVER = ("illinois_update", "gear_at", "solve_points")
KERNELS = ("REF_KERNEL", "MACHINE_KERNEL", "GEAR_KERNEL")


# ---------------------------------------------------------------------------------------
# binding a drive's kernels
# ---------------------------------------------------------------------------------------
def _source_files(fns: list[Any]) -> list[Path]:
    """Source files of ``fns`` and of the plain functions they call (recursively)."""
    seen: set[Any] = set()
    files: set[Path] = set()
    stack = list(fns)
    while stack:
        fn = stack.pop()
        if fn in seen or not isinstance(fn, types.FunctionType):
            continue
        seen.add(fn)
        files.add(Path(inspect.getsourcefile(fn) or fn.__code__.co_filename))
        stack.extend(fn.__globals__.get(n) for n in fn.__code__.co_names)
    return sorted(files)


def _compiled_module(kernels: dict[str, Any]) -> types.ModuleType:
    """This module's source as ``<cache dir>/bs_opsolve_<hash>.py``, its solver compiled with
    numba ``cache=True`` and the kernels bound (the hash covers the kernels' sources)."""
    import numba

    from blocksim.backends.numba.cache import cache_dir
    from blocksim.backends.numba.jit import Jit

    text = Path(__file__).read_text()
    h = hashlib.sha256(text.encode())
    for name in KERNELS:
        fn = kernels[name]
        h.update(f"{name}={fn.__module__}.{fn.__qualname__}".encode())
    for f in _source_files([*kernels.values(), average_output, stator_resistance, inv_park]):
        h.update(f.read_bytes())
    h.update(f"{numba.__version__} {sys.version}".encode())
    key = h.hexdigest()[:24]
    name = f"_blocksim_opsolve_{key}"
    if name in sys.modules:
        return sys.modules[name]
    try:
        d = cache_dir()
        d.mkdir(parents=True, exist_ok=True)
        path: Path | None = d / f"bs_opsolve_{key}.py"
        if not path.exists() or path.read_text() != text:
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(text)
            tmp.replace(path)
    except OSError:  # no writable cache: compile in memory
        path = None
    if path is not None:
        spec = importlib.util.spec_from_file_location(name, path)
        assert spec is not None and spec.loader is not None
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
    else:
        mod = types.ModuleType(name)
        sys.modules[name] = mod
        exec(compile(text, f"<{name}>", "exec"), vars(mod))
    g = vars(mod)
    # called from compiled code only: no CPython wrappers (a wrapper that unboxes the
    # records costs about as much to compile as the function), except solve_points'; no
    # cfunc wrappers
    jit = Jit(python_callable=False)
    for n in (*KERNELS, "average_output", "stator_resistance", "inv_park"):
        g[n] = jit.tree(kernels[n] if n in KERNELS else g[n])
    for n in SOLVER:
        g[n] = numba.njit(cache=path is not None, error_model="numpy", _nrt=False,
                          no_cpython_wrapper=n != "solve_points", no_cfunc_wrapper=True)(g[n])
    return mod


def bind(kernels: dict[str, Any], compiled: bool) -> types.SimpleNamespace:
    """``solve_points`` with ``kernels`` (REF_KERNEL, MACHINE_KERNEL, GEAR_KERNEL) bound:
    numba-compiled (disk-cached) or a plain Python clone with its own globals."""
    if compiled:
        return types.SimpleNamespace(solve_points=_compiled_module(kernels).solve_points)
    g = dict(globals())
    g.update(kernels)
    g.update({n: types.FunctionType(g[n].__code__, g, n) for n in SOLVER})
    return types.SimpleNamespace(solve_points=g["solve_points"])


def workspace(psi0: tuple[float, float]) -> tuple[np.ndarray, ...]:
    """Scratch arrays of the solver: x (machine state, flux start ψ0), e0 (empty), u/y of
    the references, machine, inverter and gearbox kernels."""
    return (np.array([psi0[0], psi0[1], 0.0]), np.zeros(0), np.zeros(3), np.zeros(2),
            np.zeros(4), np.zeros(10), np.zeros(6), np.zeros(7), np.zeros(2), np.zeros(3))
