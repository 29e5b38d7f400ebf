"""Hand-written numba loops of the two vehicle-only WLTC diagrams, for bench_vehicle_wltc.

``diagrams/examples/vehicle_wltc_simple.yaml`` (the rigid car, 33 blocks) and
``diagrams/examples/vehicle_wltc.yaml`` (the detailed car: autobody with pitch/heave, four
wheels and magic-formula tyres, 49 blocks), each as one ``numba.njit`` function written
by hand, in the manner of ``_hand_w3.py``: it calls the very same block kernels as
blocksim (each block instance's own kernels, compiled with ``jit_tree``) with the very
same parameter records (``block.record()``, passed in as arguments), but everything
around the kernels is written by hand: each block's outputs are a named stack-local
array (made once before the loop, so LLVM may keep them in registers), the inputs of a
kernel are copied from the named outputs that feed it right before the call (or the
feeding array itself, or a slice of it made before the loop, when they are one
contiguous run), the schedule is hard-coded (constants at tick 0, the road every tick,
the drivers and pedal switches every 10th tick, slip control every tick, a log row
every 100th tick) and RK4 is written out over the continuous states.

Per tick k (t = k·h), as blocksim's fixed-step loop (engine/solvers/fixed.py): outputs
of the due blocks in the plan's execution order (a block the order lists twice — a wheel
whose input comes from a block later in the order — is called twice), the log row,
discrete updates of the due blocks, then the four RK4 stages; stages 2–4 recompute only
the continuous blocks whose outputs a derivative reads (directly or through other
continuous blocks); the others are recomputed at the next tick before the log reads
them. No finite check (the engine checks every signal and state every tick).

Every block the plan computes is called, also the ones whose outputs a switch throws
away while they are logged (the detailed car's road driver and slip control); a block the
plan does not compute (the simplified car's road driver with ``mission: 1``: nothing of
it is logged, and the pedal switches never pass it, blocksim.reduction) is not called
either: the loop computes the same equations as the diagram's run, so its log equals
blocksim's bit for bit.

The loop is compiled with ``_nrt=False`` like blocksim's units (it allocates nothing; no
reference counting of the record arrays). Compiled as it stands, every kernel is a call,
and numba passes each array argument (x, z, u, y and every array of a record) as 7
machine words: that is what ``_hand_w3.py`` measures, and here it costs more than the
engine's whole overhead. Compiled inside :func:`llvm_inlining`, LLVM pastes every kernel
into the loop: the floor, as if the equations had been written there (15-30 s to
compile). ``inline="numba"`` gets the same from numba's own inliner (3-6 minutes to
compile, and a slower loop).

``build_simple(checked)`` / ``build_detailed(checked)`` check that the plan is the one
the loop was written for (order, rates, widths, logged signals) and return
``(loop, records, x0, z0)``; ``loop(n_steps, h, x0, z0, logt, logd, records)`` fills
``logt`` / ``logd`` (columns as the diagram's ``log.signals``) and returns the number of
rows written::

    loop, recs, x0, z0 = build_simple(checked)
    with llvm_inlining():
        loop(10, h, x0, z0, logt, logd, recs)  # compiles
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np
from _hand_w3 import local, zeros  # stack arrays (the W3 hand loop's intrinsic)
from numba import njit

from blocksim.backends.numba.jit import KERNEL_OPTIONS, clone, helper_functions, jit_tree
from blocksim.backends.numba.program import stage_minor
from blocksim.plan import make_plan

_INLINED: dict[Any, Any] = {}


def inline_tree(fn: Any) -> Any:
    """``fn`` compiled to be inlined by numba where it is called, with every plain
    function it calls (its helpers, theirs, …) inlined the same way: the kernel's code
    pasted into the hand loop, as if its equations were written there."""
    import numba

    if hasattr(fn, "py_func"):
        return fn
    if fn not in _INLINED:
        helpers = {name: inline_tree(h) for name, h in helper_functions(fn).items()}
        opts = {k: v for k, v in KERNEL_OPTIONS.items() if k != "_nrt"}
        _INLINED[fn] = numba.njit(inline="always", **opts)(clone(fn, helpers))
    return _INLINED[fn]


@contextmanager
def llvm_inlining() -> Iterator[None]:
    """While numba compiles a function in this context, every compiled function it links
    in (kernels, their helpers) is marked ``alwaysinline``: LLVM pastes them into it.

    numba's own inlining (``inline="always"``, :func:`inline_tree`) does the same at the
    level of numba's IR, but takes minutes for a loop of 40-70 kernel calls; LLVM does it
    in seconds. (numba links a called function's module into the caller's and optimises
    the result; its inliner leaves large kernels as calls, whose array arguments are
    passed as 7 words each.) Uses numba internals; :func:`inline_tree` does not.
    """
    import llvmlite.binding as llb
    from numba.core import codegen

    lib = codegen.CPUCodeLibrary
    original = lib._get_module_for_linking

    def for_linking(self: Any) -> Any:
        mod = original(self).clone()
        for fn in mod.functions:
            if not fn.is_declaration and fn.linkage == llb.Linkage.linkonce_odr:
                fn.add_function_attribute("alwaysinline")
        return mod

    lib._get_module_for_linking = for_linking
    try:
        yield
    finally:
        lib._get_module_for_linking = original


def kernels(checked: Any, inline: bool | str) -> Any:
    """``k(block, role)``: the block's kernel in that role, compiled as blocksim compiles
    a unit (``jit_tree``; called, or inlined by LLVM when the loop is compiled in
    :func:`llvm_inlining`), or (``inline="numba"``) inlined by numba (``inline_tree``)."""
    blk = checked.model.blocks
    jit = inline_tree if inline == "numba" else jit_tree

    def k(name: str, which: str = "output") -> Any:
        return jit(getattr(blk[name], which))
    return k


# ----------------------------------------------------------------------------------------
# plan checks
# ----------------------------------------------------------------------------------------
def _check(checked: Any, order: list[str], kinds: dict[str, tuple[str, int]],
           stage: list[str], derivs: list[str], updates: list[str],
           log: list[tuple[str, str, int]], n_sig: int, nx: int, nz: int) -> Any:
    """Fail loudly when the diagram no longer has the schedule written out by hand."""
    plan = make_plan(checked, 1000 * checked.base_step)
    names = [plan.blocks[i].name for i in plan.order]
    assert names == order, f"execution order changed: {names}"
    for bp in plan.blocks:
        kind, period = kinds.get(bp.name, ("continuous", 1))
        assert (bp.kind, bp.period, bp.offset) == (kind, period, 0), (
            bp.name, bp.kind, bp.period, bp.offset)
    got = [plan.blocks[i].name for i in stage_minor(plan, plan.minor, plan.derivs)]
    assert got == stage, got
    assert [plan.blocks[i].name for i in plan.derivs] == derivs
    assert [plan.blocks[i].name for i in plan.updates] == updates
    assert [plan.signal_owner[i] for i in plan.log_idx] == log, (
        [plan.signal_owner[i] for i in plan.log_idx])
    assert plan.log_every == 100 and abs(plan.h - 1e-3) < 1e-15
    assert (plan.n_sig, plan.x0.size, plan.z0.size) == (n_sig, nx, nz), (
        plan.n_sig, plan.x0.size, plan.z0.size)
    return plan


def _states(plan: Any, names: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """x0 and z0 of the named blocks, concatenated in that order."""
    by = {bp.name: bp for bp in plan.blocks}
    x0 = np.concatenate([plan.x0[by[n].x[0]:by[n].x[1]] for n in names])
    z0 = np.concatenate([plan.z0[by[n].z[0]:by[n].z[1]] for n in names])
    return x0, z0


# ----------------------------------------------------------------------------------------
# the simplified car: diagrams/examples/vehicle_wltc_simple.yaml
# ----------------------------------------------------------------------------------------
S_BLOCKS = ["car.env", "car.mission_is", "car.rear_is", "car.x", "car.road", "zero",
            "car.car", "car.w_M", "car.motor_rl", "car.motor_rr", "car.T_drive_rl",
            "car.T_drive_rr", "car.T_drive", "car.v", "car.driver_road", "car.driver_cycle",
            "car.accel", "car.brake", "car.steer_brake", "car.T_brake", "car.road_load",
            "car.w_ext", "car.w_ext_mean", "car.T_w_each", "car.P_motors", "car.battery",
            "P_aero", "P_wheels", "traction", "braking", "powers", "kWh", "energy"]
#: the order as the plan runs it: the constant-controlled switches are copies of the input
#: they pass, and what only they read is not computed (blocksim.reduction): the road
#: driver (mission 1) and the two switch controls
S_SKIPPED = ("car.driver_road", "car.mission_is", "car.rear_is")
S_ORDER = [n for n in [*S_BLOCKS[:21], "car.car", *S_BLOCKS[21:]] if n not in S_SKIPPED]
S_KINDS = {**{n: ("constant", 1) for n in ("car.env", "car.mission_is", "car.rear_is",
                                           "zero", "car.w_ext", "car.w_ext_mean")},
           "car.road": ("discrete", 1),
           **{n: ("discrete", 10) for n in ("car.driver_road", "car.driver_cycle",
                                            "car.accel", "car.brake")}}
S_STAGE = ["car.car", "car.w_M", "car.motor_rl", "car.motor_rr", "car.T_drive_rl",
           "car.T_drive_rr", "car.T_drive", "car.v", "car.steer_brake", "car.T_brake",
           "car.road_load", "car.car", "car.P_motors", "car.battery", "P_aero", "P_wheels",
           "traction", "braking", "powers", "kWh"]
S_DERIVS = ["car.x", "car.car", "car.motor_rl", "car.motor_rr", "car.battery", "energy"]
S_UPDATES = ["car.driver_cycle"]
S_LOG = [("car.v", "y", 0), ("car.driver_cycle", "v_ref", 0), ("car.accel", "y", 0),
         ("car.brake", "y", 0), ("car.driver_cycle", "outside", 0),
         ("car.driver_cycle", "t_outside", 0), ("car.driver_cycle", "e_rms", 0),
         ("car.battery", "SOC", 0), ("car.steer_brake", "T_ref_rl", 0),
         ("car.steer_brake", "T_regen", 0), ("car.x", "y", 0),
         *[("energy", "y", i) for i in range(7)]]


def build_simple(checked: Any, inline: bool | str = False
                 ) -> tuple[Any, tuple, np.ndarray, np.ndarray]:
    """The hand loop of the simplified car with its kernels bound in, records, x0, z0
    (``inline="numba"``: kernels inlined by numba, see :func:`kernels`)."""
    plan = _check(checked, S_ORDER, S_KINDS, S_STAGE, S_DERIVS, S_UPDATES, S_LOG,
                  100, 12, 7)
    blk = checked.model.blocks
    k = kernels(checked, inline)

    env_out = k("car.env")
    const_out = k("zero")
    int_out, int_der = k("car.x"), k("car.x", "derivative")
    road_out = k("car.road")
    wheel_out, wheel_der = k("car.car"), k("car.car", "derivative")
    gain_out = k("car.v")
    mot_out, mot_der = k("car.motor_rl"), k("car.motor_rl", "derivative")
    sum_out = k("car.T_drive")
    dc_out, dc_upd = k("car.driver_cycle"), k("car.driver_cycle", "update")
    sb_out = k("car.steer_brake")
    rl_out = k("car.road_load")
    bat_out, bat_der = k("car.battery"), k("car.battery", "derivative")
    prod_out = k("P_aero")
    sat_out = k("traction")
    mux_out = k("powers")
    same = {"car.v": ["car.w_M", "car.T_w_each", "car.w_ext_mean", "kWh"],
            "car.x": ["energy"], "car.motor_rl": ["car.motor_rr"],
            "car.T_drive": ["car.T_brake", "car.w_ext", "car.P_motors"],
            "P_aero": ["P_wheels"], "traction": ["braking"]}
    for a, bs in same.items():
        for b in bs:
            for w in ("output", "derivative"):
                assert getattr(blk[a], w) is getattr(blk[b], w), (a, b, w)

    @njit(error_model="numpy", _nrt=False)
    def hand_simple(n_steps, h, x0, z0, logt, logd, P):
        (P_env, P_mis, P_rear, P_x, P_road, P_zero, P_car, P_wM, P_mrl, P_mrr, P_tdrl,
         P_tdrr, P_td, P_v, P_dr, P_dc, P_acc, P_brk, P_sb, P_Tb, P_rl, P_wext, P_wem,
         P_Tw, P_Pm, P_bat, P_pa, P_pw, P_tr, P_br, P_pow, P_kwh, P_en) = P
        e0 = zeros(local(0, 0))           # the x / z of blocks without states,
        #                                   the u of sources
        # ---- signals: each block's outputs, named after the block
        env = zeros(local(0, 4))          # rho, v_wind, T_amb, p_amb
        xpos = zeros(local(0, 1))         # x.y (distance)
        road = zeros(local(0, 7))         # mu_fl, mu_fr, mu_rl, mu_rr, alpha, kappa, s
        zero = zeros(local(0, 1))
        car = zeros(local(0, 5))          # w, T_load, T_fric, P_brake, P_roll
        wM = zeros(local(0, 1))
        mrl = zeros(local(0, 5))          # T_w, T_e, w_M, P_elec, P_loss
        mrr = zeros(local(0, 5))
        td = zeros(local(0, 1))           # T_drive.y
        v = zeros(local(0, 1))            # v.y
        dc = zeros(local(0, 9))           # cycle driver: accel, brake, v_ref, a_des, outside,
        #                                   t_outside, e_rms, band_lo, band_hi
        acc = zeros(local(0, 1))
        brk = zeros(local(0, 1))
        sb = zeros(local(0, 9))           # T_ref_rl, T_ref_rr, T_brake_fl..rr, T_regen, ...
        Tb = zeros(local(0, 1))           # T_brake.y
        rl = zeros(local(0, 4))           # road_load: F_res, F_aero, F_grade, Fz
        wext = zeros(local(0, 1))
        wem = zeros(local(0, 1))          # w_ext_mean.y
        Tw = zeros(local(0, 1))           # T_w_each.y
        Pm = zeros(local(0, 1))           # P_motors.y
        bat = zeros(local(0, 5))          # SOC, v, i, P_loss, P_chem
        pa = zeros(local(0, 1))           # P_aero.y
        pw = zeros(local(0, 1))           # P_wheels.y
        tr = zeros(local(0, 1))
        br = zeros(local(0, 1))
        pw7 = zeros(local(0, 7))          # powers.y
        kwh = zeros(local(0, 7))
        en = zeros(local(0, 7))           # energy.y
        w_car = car[0:1]                  # inputs that are a run of one block's outputs
        T_load = car[1:2]
        sb_brakes = sb[2:6]
        # ---- inputs of the blocks that read several blocks' outputs
        u_car = zeros(local(0, 5))        # T_drive, T_brake, F_res, Fz, w_ext
        u_mrl = zeros(local(0, 2))        # T_ref, w_w
        u_mrr = zeros(local(0, 2))
        u_td = zeros(local(0, 2))
        u_sb = zeros(local(0, 4))         # accel, brake, w_M_rl, w_M_rr
        u_rl = zeros(local(0, 4))         # v, rho, v_wind, alpha
        u_wext = zeros(local(0, 2))
        u_Pm = zeros(local(0, 2))
        u_pa = zeros(local(0, 2))
        u_pw = zeros(local(0, 2))
        u_pow = zeros(local(0, 7))
        # ---- states: x at the step start, xs the stage value the kernels see, k1..k4
        x_x = local(0, 1)
        x_car = local(0, 1)
        x_mrl = local(0, 1)
        x_mrr = local(0, 1)
        x_bat = local(0, 1)
        x_en = local(0, 7)
        x_x[0] = x0[0]
        x_car[0] = x0[1]
        x_mrl[0] = x0[2]
        x_mrr[0] = x0[3]
        x_bat[0] = x0[4]
        for i in range(7):
            x_en[i] = x0[5 + i]
        xs_x = local(0, 1)
        xs_car = local(0, 1)
        xs_mrl = local(0, 1)
        xs_mrr = local(0, 1)
        xs_bat = local(0, 1)
        xs_en = local(0, 7)
        k_x = zeros(local(4, 1))
        k_car = zeros(local(4, 1))
        k_mrl = zeros(local(4, 1))
        k_mrr = zeros(local(4, 1))
        k_bat = zeros(local(4, 1))
        k_en = zeros(local(4, 7))
        z_dc = local(0, 3)
        for i in range(3):
            z_dc[i] = z0[4 + i]
        h2 = h * 0.5
        b16 = h * (1.0 / 6.0)
        b13 = h * (1.0 / 3.0)
        row = 0
        for k in range(n_steps + 1):
            first = k == 0
            drv = k % 10 == 0  # the drivers and the pedal switches (period 10 ticks)
            for s in range(4):  # s = 0: the tick's outputs, log, updates; RK4 stages 1-4
                if s == 0:
                    ts = k * h
                    xs_x[0] = x_x[0]
                    xs_car[0] = x_car[0]
                    xs_mrl[0] = x_mrl[0]
                    xs_mrr[0] = x_mrr[0]
                    xs_bat[0] = x_bat[0]
                    for i in range(7):
                        xs_en[i] = x_en[i]
                elif s == 3:
                    ts = (k + 1.0) * h
                    xs_x[0] = x_x[0] + h * k_x[2, 0]
                    xs_car[0] = x_car[0] + h * k_car[2, 0]
                    xs_mrl[0] = x_mrl[0] + h * k_mrl[2, 0]
                    xs_mrr[0] = x_mrr[0] + h * k_mrr[2, 0]
                    xs_bat[0] = x_bat[0] + h * k_bat[2, 0]
                    for i in range(7):
                        xs_en[i] = x_en[i] + h * k_en[2, i]
                else:
                    ts = (k + 0.5) * h
                    xs_x[0] = x_x[0] + h2 * k_x[s - 1, 0]
                    xs_car[0] = x_car[0] + h2 * k_car[s - 1, 0]
                    xs_mrl[0] = x_mrl[0] + h2 * k_mrl[s - 1, 0]
                    xs_mrr[0] = x_mrr[0] + h2 * k_mrr[s - 1, 0]
                    xs_bat[0] = x_bat[0] + h2 * k_bat[s - 1, 0]
                    for i in range(7):
                        xs_en[i] = x_en[i] + h2 * k_en[s - 1, i]
                # ============ outputs in execution order; in stages 2-4 only the
                # continuous ones a derivative reads (discrete outputs held)
                major = s == 0
                if major and first:
                    env_out(ts, e0, e0, e0, P_env, env)
                if major:
                    int_out(ts, xs_x, e0, v, P_x, xpos)
                    road_out(ts, e0, e0, xpos, P_road, road)
                if major and first:
                    const_out(ts, e0, e0, e0, P_zero, zero)
                u_car[0] = td[0]
                u_car[1] = Tb[0]
                u_car[2] = rl[0]
                u_car[3] = rl[3]
                u_car[4] = wem[0]
                wheel_out(ts, xs_car, e0, u_car, P_car, car)
                gain_out(ts, e0, e0, w_car, P_wM, wM)
                u_mrl[0] = sb[0]
                u_mrl[1] = car[0]
                mot_out(ts, xs_mrl, e0, u_mrl, P_mrl, mrl)
                u_mrr[0] = sb[1]
                u_mrr[1] = car[0]
                mot_out(ts, xs_mrr, e0, u_mrr, P_mrr, mrr)
                u_td[0] = mrl[0]  # the switches T_drive_rl/rr: copies (rear_torque 0)
                u_td[1] = mrr[0]
                sum_out(ts, e0, e0, u_td, P_td, td)
                gain_out(ts, e0, e0, w_car, P_v, v)
                if major and drv:
                    dc_out(ts, e0, z_dc, v, P_dc, dc)
                    acc[0] = dc[0]  # the pedal switches: copies (mission 1)
                    brk[0] = dc[1]
                u_sb[0] = acc[0]
                u_sb[1] = brk[0]
                u_sb[2] = wM[0]
                u_sb[3] = wM[0]
                sb_out(ts, e0, e0, u_sb, P_sb, sb)
                sum_out(ts, e0, e0, sb_brakes, P_Tb, Tb)
                u_rl[0] = v[0]
                u_rl[1] = env[0]
                u_rl[2] = env[1]
                u_rl[3] = road[4]
                rl_out(ts, e0, e0, u_rl, P_rl, rl)
                u_car[0] = td[0]
                u_car[1] = Tb[0]
                u_car[2] = rl[0]
                u_car[3] = rl[3]
                u_car[4] = wem[0]
                wheel_out(ts, xs_car, e0, u_car, P_car, car)
                if major and first:
                    u_wext[0] = zero[0]
                    u_wext[1] = zero[0]
                    sum_out(ts, e0, e0, u_wext, P_wext, wext)
                    gain_out(ts, e0, e0, wext, P_wem, wem)
                if major:
                    gain_out(ts, e0, e0, T_load, P_Tw, Tw)
                u_Pm[0] = mrl[3]
                u_Pm[1] = mrr[3]
                sum_out(ts, e0, e0, u_Pm, P_Pm, Pm)
                bat_out(ts, xs_bat, e0, Pm, P_bat, bat)
                u_pa[0] = rl[1]
                u_pa[1] = v[0]
                prod_out(ts, e0, e0, u_pa, P_pa, pa)
                u_pw[0] = td[0]
                u_pw[1] = car[0]
                prod_out(ts, e0, e0, u_pw, P_pw, pw)
                sat_out(ts, e0, e0, pw, P_tr, tr)
                sat_out(ts, e0, e0, pw, P_br, br)
                u_pow[0] = bat[4]
                u_pow[1] = Pm[0]
                u_pow[2] = tr[0]
                u_pow[3] = br[0]
                u_pow[4] = car[3]
                u_pow[5] = car[4]
                u_pow[6] = pa[0]
                mux_out(ts, e0, e0, u_pow, P_pow, pw7)
                gain_out(ts, e0, e0, pw7, P_kwh, kwh)
                if major:
                    int_out(ts, xs_en, e0, kwh, P_en, en)
                    # ======== log (every 100th tick)
                    if k % 100 == 0:
                        logt[row] = ts
                        logd[row, 0] = v[0]
                        logd[row, 1] = dc[2]
                        logd[row, 2] = acc[0]
                        logd[row, 3] = brk[0]
                        logd[row, 4] = dc[4]
                        logd[row, 5] = dc[5]
                        logd[row, 6] = dc[6]
                        logd[row, 7] = bat[0]
                        logd[row, 8] = sb[0]
                        logd[row, 9] = sb[6]
                        logd[row, 10] = xpos[0]
                        for i in range(7):
                            logd[row, 11 + i] = en[i]
                        row += 1
                    # ======== discrete updates, on this tick's outputs
                    if drv:
                        dc_upd(ts, e0, z_dc, v, P_dc)
                    if k == n_steps:
                        return row
                # ============ derivatives of stage s
                int_der(ts, xs_x, e0, v, P_x, k_x[s])
                wheel_der(ts, xs_car, e0, u_car, P_car, k_car[s])
                u_mrl[0] = sb[0]  # steer & brake ran after the motors
                u_mrl[1] = car[0]
                mot_der(ts, xs_mrl, e0, u_mrl, P_mrl, k_mrl[s])
                u_mrr[0] = sb[1]
                u_mrr[1] = car[0]
                mot_der(ts, xs_mrr, e0, u_mrr, P_mrr, k_mrr[s])
                bat_der(ts, xs_bat, e0, Pm, P_bat, k_bat[s])
                int_der(ts, xs_en, e0, kwh, P_en, k_en[s])
            x_x[0] = (x_x[0] + b16 * k_x[0, 0] + b13 * k_x[1, 0] + b13 * k_x[2, 0]
                      + b16 * k_x[3, 0])
            x_car[0] = (x_car[0] + b16 * k_car[0, 0] + b13 * k_car[1, 0]
                        + b13 * k_car[2, 0] + b16 * k_car[3, 0])
            x_mrl[0] = (x_mrl[0] + b16 * k_mrl[0, 0] + b13 * k_mrl[1, 0]
                        + b13 * k_mrl[2, 0] + b16 * k_mrl[3, 0])
            x_mrr[0] = (x_mrr[0] + b16 * k_mrr[0, 0] + b13 * k_mrr[1, 0]
                        + b13 * k_mrr[2, 0] + b16 * k_mrr[3, 0])
            x_bat[0] = (x_bat[0] + b16 * k_bat[0, 0] + b13 * k_bat[1, 0]
                        + b13 * k_bat[2, 0] + b16 * k_bat[3, 0])
            for i in range(7):
                x_en[i] = (x_en[i] + b16 * k_en[0, i] + b13 * k_en[1, i]
                           + b13 * k_en[2, i] + b16 * k_en[3, i])
        return row

    recs = tuple(blk[n].record() for n in S_BLOCKS)
    x0, z0 = _states(plan, ["car.x", "car.car", "car.motor_rl", "car.motor_rr",
                            "car.battery", "energy", "car.driver_road", "car.driver_cycle"])
    return hand_simple, recs, x0, z0


# ----------------------------------------------------------------------------------------
# the detailed car: diagrams/examples/vehicle_wltc.yaml
# ----------------------------------------------------------------------------------------
D_BLOCKS = ["car.env", "car.mission_is", "car.request_is", "car.slip_on", "car.rear_is",
            "car.no_torque", "car.chassis.no_drive", "zero", "car.chassis.body", "car.road",
            "car.driver_road", "car.driver_cycle", "car.accel", "car.brake",
            "car.chassis.wheel_rl", "car.w_M_rl", "car.motor_rl", "car.T_drive_rl",
            "car.chassis.tyre_rl", "car.chassis.wheel_rr", "car.w_M_rr", "car.steer_brake",
            "car.motor_rr", "car.T_drive_rr", "car.chassis.tyre_rr", "car.chassis.wheel_fl",
            "car.chassis.tyre_fl", "car.chassis.wheel_fr", "car.chassis.tyre_fr",
            "car.T_req_rl", "car.T_req_rr", "car.slip_rl", "car.slip_rr", "car.T_ref_rl",
            "car.T_ref_rr", "car.P_motors", "car.battery", "P_brake", "P_slip", "P_roll",
            "P_aero", "P_wheel_rl", "P_wheel_rr", "P_wheels", "traction", "braking", "powers",
            "kWh", "energy"]
_W = "car.chassis.wheel_"
_T = "car.chassis.tyre_"
#: the order as the plan runs it: the constant-controlled switches are copies of the input
#: they pass, and their four controls are not computed (blocksim.reduction)
D_SKIPPED = ("car.mission_is", "car.request_is", "car.slip_on", "car.rear_is")
D_ORDER = [n for n in [*D_BLOCKS[:24], _W + "rl", _T + "rr", _W + "rr", _W + "fl", _T + "fl",
                       _W + "fl", _W + "fr", _T + "fr", "car.chassis.body", _W + "fr",
                       *D_BLOCKS[29:]] if n not in D_SKIPPED]
D_KINDS = {**{n: ("constant", 1) for n in D_BLOCKS[:8]},
           "car.road": ("discrete", 1), "car.slip_rl": ("discrete", 1),
           "car.slip_rr": ("discrete", 1),
           **{n: ("discrete", 10) for n in ("car.driver_road", "car.driver_cycle",
                                            "car.accel", "car.brake")}}
D_STAGE = [n for n in D_ORDER if n not in D_KINDS and n != "energy"]
D_DERIVS = ["car.chassis.body", _W + "rl", "car.motor_rl", _T + "rl", _W + "rr",
            "car.motor_rr", _T + "rr", _W + "fl", _T + "fl", _W + "fr", _T + "fr",
            "car.battery", "energy"]
D_UPDATES = ["car.driver_road", "car.driver_cycle", "car.slip_rl", "car.slip_rr"]
D_LOG = [("car.chassis.body", "v", 0), ("car.driver_cycle", "v_ref", 0),
         ("car.accel", "y", 0), ("car.brake", "y", 0), ("car.driver_cycle", "outside", 0),
         ("car.driver_cycle", "t_outside", 0), ("car.driver_cycle", "e_rms", 0),
         ("car.battery", "SOC", 0), ("car.T_ref_rl", "y", 0),
         ("car.steer_brake", "T_regen", 0), (_T + "rl", "slip", 0), (_T + "fl", "slip", 0),
         ("car.chassis.body", "x", 0), ("car.steer_brake", "T_demand", 0),
         *[("car.steer_brake", f"T_brake_{w}", 0) for w in ("fl", "fr", "rl", "rr")],
         ("car.slip_rl", "mode", 0), ("car.slip_rr", "mode", 0),
         ("car.driver_road", "lap", 0), *[("energy", "y", i) for i in range(8)]]


def build_detailed(checked: Any, inline: bool | str = False
                   ) -> tuple[Any, tuple, np.ndarray, np.ndarray]:
    """The hand loop of the detailed car with its kernels bound in, records, x0, z0
    (``inline="numba"``: kernels inlined by numba, see :func:`kernels`)."""
    plan = _check(checked, D_ORDER, D_KINDS, D_STAGE, D_DERIVS, D_UPDATES, D_LOG,
                  156, 25, 35)
    blk = checked.model.blocks
    k = kernels(checked, inline)

    env_out = k("car.env")
    const_out = k("zero")
    body_out, body_der = k("car.chassis.body"), k("car.chassis.body", "derivative")
    road_out = k("car.road")
    dr_out, dr_upd = k("car.driver_road"), k("car.driver_road", "update")
    dc_out, dc_upd = k("car.driver_cycle"), k("car.driver_cycle", "update")
    wheel_out, wheel_der = k(_W + "rl"), k(_W + "rl", "derivative")
    gain_out = k("car.w_M_rl")
    mot_out, mot_der = k("car.motor_rl"), k("car.motor_rl", "derivative")
    tyre_out, tyre_der = k(_T + "rl"), k(_T + "rl", "derivative")
    sb_out = k("car.steer_brake")
    slip_out, slip_upd = k("car.slip_rl"), k("car.slip_rl", "update")
    sum_out = k("car.P_motors")
    bat_out, bat_der = k("car.battery"), k("car.battery", "derivative")
    prod_out = k("P_aero")
    sat_out = k("traction")
    mux_out = k("powers")
    int_out, int_der = k("energy"), k("energy", "derivative")
    same = {"zero": D_BLOCKS[5:7], _W + "rl": [_W + "rr", _W + "fl", _W + "fr"],
            "car.w_M_rl": ["car.w_M_rr", "kWh"],
            "car.motor_rl": ["car.motor_rr"], _T + "rl": [_T + "rr", _T + "fl", _T + "fr"],
            "car.slip_rl": ["car.slip_rr"], "car.P_motors": ["P_brake", "P_slip", "P_roll",
                                                             "P_wheels"],
            "P_aero": ["P_wheel_rl", "P_wheel_rr"], "traction": ["braking"]}
    for a, bs in same.items():
        for b in bs:
            for w in ("output", "derivative", "update"):
                assert getattr(blk[a], w) is getattr(blk[b], w), (a, b, w)

    @njit(error_model="numpy", _nrt=False)
    def hand_detailed(n_steps, h, x0, z0, logt, logd, P):
        (P_env, P_mis, P_req, P_slon, P_rear, P_noT, P_nod, P_zero, P_body, P_road, P_dr,
         P_dc, P_acc, P_brk, P_wrl, P_wMrl, P_mrl, P_tdrl, P_trl, P_wrr, P_wMrr, P_sb,
         P_mrr, P_tdrr, P_trr, P_wfl, P_tfl, P_wfr, P_tfr, P_rqrl, P_rqrr, P_srl, P_srr,
         P_rfrl, P_rfrr, P_Pm, P_bat, P_Pb, P_Ps, P_Pr, P_pa, P_pwrl, P_pwrr, P_pw, P_tr,
         P_br, P_pow, P_kwh, P_en) = P
        e0 = zeros(local(0, 0))           # the x / z of blocks without states,
        #                                   the u of sources
        # ---- signals: each block's outputs, named after the block
        env = zeros(local(0, 4))          # rho, v_wind, T_amb, p_amb
        noT = zeros(local(0, 1))          # the constants
        nod = zeros(local(0, 1))
        zero = zeros(local(0, 1))
        body = zeros(local(0, 9))         # v, x, a, Fz_front, Fz_rear, F_aero, F_grade,
        #                                   pitch, heave
        road = zeros(local(0, 7))         # mu_fl, mu_fr, mu_rl, mu_rr, alpha, kappa, s
        dr = zeros(local(0, 6))           # road driver: accel, brake, v_ref, a_des, lap, ...
        dc = zeros(local(0, 9))           # cycle driver: accel, brake, v_ref, a_des, outside,
        #                                   t_outside, e_rms, band_lo, band_hi
        acc = zeros(local(0, 1))
        brk = zeros(local(0, 1))
        wrl = zeros(local(0, 5))          # wheels: w, T_load, T_fric, P_brake, P_roll
        wrr = zeros(local(0, 5))
        wfl = zeros(local(0, 5))
        wfr = zeros(local(0, 5))
        trl = zeros(local(0, 4))          # tyres: Fx, slip, P_slip, kappa
        trr = zeros(local(0, 4))
        tfl = zeros(local(0, 4))
        tfr = zeros(local(0, 4))
        wMrl = zeros(local(0, 1))
        wMrr = zeros(local(0, 1))
        mrl = zeros(local(0, 5))          # motors: T_w, T_e, w_M, P_elec, P_loss
        mrr = zeros(local(0, 5))
        tdrl = zeros(local(0, 1))         # T_drive_rl.y
        tdrr = zeros(local(0, 1))
        sb = zeros(local(0, 9))           # T_ref_rl, T_ref_rr, T_brake_fl..rr, T_regen,
        #                                   T_demand, P_regen
        rqrl = zeros(local(0, 1))         # T_req_rl.y
        rqrr = zeros(local(0, 1))
        srl = zeros(local(0, 5))          # slip control: T_out, mode, dT, a, T_L
        srr = zeros(local(0, 5))
        rfrl = zeros(local(0, 1))         # T_ref_rl.y
        rfrr = zeros(local(0, 1))
        Pm = zeros(local(0, 1))
        bat = zeros(local(0, 5))          # SOC, v, i, P_loss, P_chem
        Pb = zeros(local(0, 1))           # P_brake.y
        Ps = zeros(local(0, 1))           # P_slip.y
        Pr = zeros(local(0, 1))           # P_roll.y
        pa = zeros(local(0, 1))           # P_aero.y
        pwrl = zeros(local(0, 1))
        pwrr = zeros(local(0, 1))
        pw = zeros(local(0, 1))           # P_wheels.y
        tr = zeros(local(0, 1))
        br = zeros(local(0, 1))
        pw8 = zeros(local(0, 8))          # powers.y
        kwh = zeros(local(0, 8))
        en = zeros(local(0, 8))           # energy.y
        pos_body = body[1:2]              # inputs that are a run of one block's outputs
        v_body = body[0:1]
        w_rl = wrl[0:1]
        w_rr = wrr[0:1]
        # ---- inputs of the blocks that read several blocks' outputs
        u_body = zeros(local(0, 7))       # Fx_fl, Fx_fr, Fx_rl, Fx_rr, rho, v_wind, alpha
        u_dr = zeros(local(0, 2))         # x, v
        u_wrl = zeros(local(0, 5))        # wheels: T_drive, T_brake, Fx, Fz, w_ext
        u_wrr = zeros(local(0, 5))
        u_wfl = zeros(local(0, 5))
        u_wfr = zeros(local(0, 5))
        u_trl = zeros(local(0, 4))        # tyres: w, v, Fz, mu
        u_trr = zeros(local(0, 4))
        u_tfl = zeros(local(0, 4))
        u_tfr = zeros(local(0, 4))
        u_mrl = zeros(local(0, 2))        # motors: T_ref, w_w
        u_mrr = zeros(local(0, 2))
        u_sb = zeros(local(0, 4))         # accel, brake, w_M_rl, w_M_rr
        u_srl = zeros(local(0, 2))        # slip control: T_in, w
        u_srr = zeros(local(0, 2))
        u_Pm = zeros(local(0, 2))
        u_P4 = zeros(local(0, 4))         # P_brake, P_slip, P_roll (in turn)
        u_pa = zeros(local(0, 2))
        u_pwrl = zeros(local(0, 2))
        u_pwrr = zeros(local(0, 2))
        u_pw = zeros(local(0, 2))
        u_pow = zeros(local(0, 8))
        # ---- states: x at the step start, xs the stage value the kernels see, k1..k4
        x_body = local(0, 6)              # v, x, z, ż, θ, θ̇
        x_w = local(0, 4)                 # wheel speeds rl, rr, fl, fr
        x_m = local(0, 2)                 # motor torques rl, rr
        x_t = local(0, 4)                 # tyre deflections rl, rr, fl, fr
        x_bat = local(0, 1)
        x_en = local(0, 8)
        for i in range(6):
            x_body[i] = x0[i]
        for i in range(4):
            x_w[i] = x0[6 + i]
            x_t[i] = x0[12 + i]
        for i in range(2):
            x_m[i] = x0[10 + i]
        x_bat[0] = x0[16]
        for i in range(8):
            x_en[i] = x0[17 + i]
        xs_body = local(0, 6)
        xs_w = local(0, 4)
        xs_m = local(0, 2)
        xs_t = local(0, 4)
        xs_bat = local(0, 1)
        xs_en = local(0, 8)
        xs_wrl = xs_w[0:1]                # each block's own state
        xs_wrr = xs_w[1:2]
        xs_wfl = xs_w[2:3]
        xs_wfr = xs_w[3:4]
        xs_mrl = xs_m[0:1]
        xs_mrr = xs_m[1:2]
        xs_trl = xs_t[0:1]
        xs_trr = xs_t[1:2]
        xs_tfl = xs_t[2:3]
        xs_tfr = xs_t[3:4]
        k_body = zeros(local(4, 6))
        k_w = zeros(local(4, 4))
        k_m = zeros(local(4, 2))
        k_t = zeros(local(4, 4))
        k_bat = zeros(local(4, 1))
        k_en = zeros(local(4, 8))
        z_dr = local(0, 4)
        z_dc = local(0, 3)
        z_srl = local(0, 14)
        z_srr = local(0, 14)
        for i in range(4):
            z_dr[i] = z0[i]
        for i in range(3):
            z_dc[i] = z0[4 + i]
        for i in range(14):
            z_srl[i] = z0[7 + i]
            z_srr[i] = z0[21 + i]
        h2 = h * 0.5
        b16 = h * (1.0 / 6.0)
        b13 = h * (1.0 / 3.0)
        row = 0
        for k in range(n_steps + 1):
            first = k == 0
            drv = k % 10 == 0  # the drivers and the pedal switches (period 10 ticks)
            for s in range(4):  # s = 0: the tick's outputs, log, updates; RK4 stages 1-4
                if s == 0:
                    ts = k * h
                    c = 0.0
                    j = 0
                elif s == 3:
                    ts = (k + 1.0) * h
                    c = h
                    j = 2
                else:
                    ts = (k + 0.5) * h
                    c = h2
                    j = s - 1
                if s == 0:
                    for i in range(6):
                        xs_body[i] = x_body[i]
                    for i in range(4):
                        xs_w[i] = x_w[i]
                        xs_t[i] = x_t[i]
                    for i in range(2):
                        xs_m[i] = x_m[i]
                    xs_bat[0] = x_bat[0]
                    for i in range(8):
                        xs_en[i] = x_en[i]
                else:
                    for i in range(6):
                        xs_body[i] = x_body[i] + c * k_body[j, i]
                    for i in range(4):
                        xs_w[i] = x_w[i] + c * k_w[j, i]
                        xs_t[i] = x_t[i] + c * k_t[j, i]
                    for i in range(2):
                        xs_m[i] = x_m[i] + c * k_m[j, i]
                    xs_bat[0] = x_bat[0] + c * k_bat[j, 0]
                    for i in range(8):
                        xs_en[i] = x_en[i] + c * k_en[j, i]
                # ============ outputs in execution order; in stages 2-4 only the
                # continuous ones a derivative reads (discrete outputs held)
                major = s == 0
                if major and first:
                    env_out(ts, e0, e0, e0, P_env, env)
                    const_out(ts, e0, e0, e0, P_noT, noT)
                    const_out(ts, e0, e0, e0, P_nod, nod)
                    const_out(ts, e0, e0, e0, P_zero, zero)
                u_body[0] = tfl[0]
                u_body[1] = tfr[0]
                u_body[2] = trl[0]
                u_body[3] = trr[0]
                u_body[4] = env[0]
                u_body[5] = env[1]
                u_body[6] = road[4]
                body_out(ts, xs_body, e0, u_body, P_body, body)
                if major:
                    road_out(ts, e0, e0, pos_body, P_road, road)
                    if drv:
                        u_dr[0] = body[1]
                        u_dr[1] = body[0]
                        dr_out(ts, e0, z_dr, u_dr, P_dr, dr)
                        dc_out(ts, e0, z_dc, v_body, P_dc, dc)
                        acc[0] = dc[0]  # the pedal switches: copies (mission 1)
                        brk[0] = dc[1]
                u_wrl[0] = tdrl[0]
                u_wrl[1] = sb[4]
                u_wrl[2] = trl[0]
                u_wrl[3] = body[4]
                u_wrl[4] = zero[0]
                wheel_out(ts, xs_wrl, e0, u_wrl, P_wrl, wrl)
                gain_out(ts, e0, e0, w_rl, P_wMrl, wMrl)
                u_mrl[0] = rfrl[0]
                u_mrl[1] = wrl[0]
                mot_out(ts, xs_mrl, e0, u_mrl, P_mrl, mrl)
                tdrl[0] = mrl[0]  # T_drive_rl: a copy (rear_torque 0)
                u_trl[0] = wrl[0]
                u_trl[1] = body[0]
                u_trl[2] = body[4]
                u_trl[3] = road[2]
                tyre_out(ts, xs_trl, e0, u_trl, P_trl, trl)
                u_wrr[0] = tdrr[0]
                u_wrr[1] = sb[5]
                u_wrr[2] = trr[0]
                u_wrr[3] = body[4]
                u_wrr[4] = zero[0]
                wheel_out(ts, xs_wrr, e0, u_wrr, P_wrr, wrr)
                gain_out(ts, e0, e0, w_rr, P_wMrr, wMrr)
                u_sb[0] = acc[0]
                u_sb[1] = brk[0]
                u_sb[2] = wMrl[0]
                u_sb[3] = wMrr[0]
                sb_out(ts, e0, e0, u_sb, P_sb, sb)
                u_mrr[0] = rfrr[0]
                u_mrr[1] = wrr[0]
                mot_out(ts, xs_mrr, e0, u_mrr, P_mrr, mrr)
                tdrr[0] = mrr[0]
                u_wrl[0] = tdrl[0]
                u_wrl[1] = sb[4]
                u_wrl[2] = trl[0]
                u_wrl[3] = body[4]
                wheel_out(ts, xs_wrl, e0, u_wrl, P_wrl, wrl)
                u_trr[0] = wrr[0]
                u_trr[1] = body[0]
                u_trr[2] = body[4]
                u_trr[3] = road[3]
                tyre_out(ts, xs_trr, e0, u_trr, P_trr, trr)
                u_wrr[0] = tdrr[0]
                u_wrr[1] = sb[5]
                u_wrr[2] = trr[0]
                u_wrr[3] = body[4]
                wheel_out(ts, xs_wrr, e0, u_wrr, P_wrr, wrr)
                u_wfl[0] = noT[0]
                u_wfl[1] = sb[2]
                u_wfl[2] = tfl[0]
                u_wfl[3] = body[3]
                u_wfl[4] = nod[0]
                wheel_out(ts, xs_wfl, e0, u_wfl, P_wfl, wfl)
                u_tfl[0] = wfl[0]
                u_tfl[1] = body[0]
                u_tfl[2] = body[3]
                u_tfl[3] = road[0]
                tyre_out(ts, xs_tfl, e0, u_tfl, P_tfl, tfl)
                u_wfl[2] = tfl[0]
                wheel_out(ts, xs_wfl, e0, u_wfl, P_wfl, wfl)
                u_wfr[0] = noT[0]
                u_wfr[1] = sb[3]
                u_wfr[2] = tfr[0]
                u_wfr[3] = body[3]
                u_wfr[4] = nod[0]
                wheel_out(ts, xs_wfr, e0, u_wfr, P_wfr, wfr)
                u_tfr[0] = wfr[0]
                u_tfr[1] = body[0]
                u_tfr[2] = body[3]
                u_tfr[3] = road[1]
                tyre_out(ts, xs_tfr, e0, u_tfr, P_tfr, tfr)
                u_body[0] = tfl[0]
                u_body[1] = tfr[0]
                u_body[2] = trl[0]
                u_body[3] = trr[0]
                body_out(ts, xs_body, e0, u_body, P_body, body)
                u_wfr[2] = tfr[0]
                u_wfr[3] = body[3]
                wheel_out(ts, xs_wfr, e0, u_wfr, P_wfr, wfr)
                rqrl[0] = sb[0]  # T_req_rl/rr: copies of steer & brake's references
                rqrr[0] = sb[1]
                if major:
                    u_srl[0] = rqrl[0]
                    u_srl[1] = wMrl[0]
                    slip_out(ts, e0, z_srl, u_srl, P_srl, srl)
                    u_srr[0] = rqrr[0]
                    u_srr[1] = wMrr[0]
                    slip_out(ts, e0, z_srr, u_srr, P_srr, srr)
                rfrl[0] = rqrl[0]  # T_ref_rl/rr: copies (slip_control 0; slip control
                rfrr[0] = rqrr[0]  # still runs: its mode is logged)
                u_Pm[0] = mrl[3]
                u_Pm[1] = mrr[3]
                sum_out(ts, e0, e0, u_Pm, P_Pm, Pm)
                bat_out(ts, xs_bat, e0, Pm, P_bat, bat)
                u_P4[0] = wfl[3]
                u_P4[1] = wfr[3]
                u_P4[2] = wrl[3]
                u_P4[3] = wrr[3]
                sum_out(ts, e0, e0, u_P4, P_Pb, Pb)
                u_P4[0] = tfl[2]
                u_P4[1] = tfr[2]
                u_P4[2] = trl[2]
                u_P4[3] = trr[2]
                sum_out(ts, e0, e0, u_P4, P_Ps, Ps)
                u_P4[0] = wfl[4]
                u_P4[1] = wfr[4]
                u_P4[2] = wrl[4]
                u_P4[3] = wrr[4]
                sum_out(ts, e0, e0, u_P4, P_Pr, Pr)
                u_pa[0] = body[5]
                u_pa[1] = body[0]
                prod_out(ts, e0, e0, u_pa, P_pa, pa)
                u_pwrl[0] = tdrl[0]
                u_pwrl[1] = wrl[0]
                prod_out(ts, e0, e0, u_pwrl, P_pwrl, pwrl)
                u_pwrr[0] = tdrr[0]
                u_pwrr[1] = wrr[0]
                prod_out(ts, e0, e0, u_pwrr, P_pwrr, pwrr)
                u_pw[0] = pwrl[0]
                u_pw[1] = pwrr[0]
                sum_out(ts, e0, e0, u_pw, P_pw, pw)
                sat_out(ts, e0, e0, pw, P_tr, tr)
                sat_out(ts, e0, e0, pw, P_br, br)
                u_pow[0] = bat[4]
                u_pow[1] = Pm[0]
                u_pow[2] = tr[0]
                u_pow[3] = br[0]
                u_pow[4] = Pb[0]
                u_pow[5] = Ps[0]
                u_pow[6] = Pr[0]
                u_pow[7] = pa[0]
                mux_out(ts, e0, e0, u_pow, P_pow, pw8)
                gain_out(ts, e0, e0, pw8, P_kwh, kwh)
                if major:
                    int_out(ts, xs_en, e0, kwh, P_en, en)
                    # ======== log (every 100th tick)
                    if k % 100 == 0:
                        logt[row] = ts
                        logd[row, 0] = body[0]
                        logd[row, 1] = dc[2]
                        logd[row, 2] = acc[0]
                        logd[row, 3] = brk[0]
                        logd[row, 4] = dc[4]
                        logd[row, 5] = dc[5]
                        logd[row, 6] = dc[6]
                        logd[row, 7] = bat[0]
                        logd[row, 8] = rfrl[0]
                        logd[row, 9] = sb[6]
                        logd[row, 10] = trl[1]
                        logd[row, 11] = tfl[1]
                        logd[row, 12] = body[1]
                        logd[row, 13] = sb[7]
                        for i in range(4):
                            logd[row, 14 + i] = sb[2 + i]
                        logd[row, 18] = srl[1]
                        logd[row, 19] = srr[1]
                        logd[row, 20] = dr[4]
                        for i in range(8):
                            logd[row, 21 + i] = en[i]
                        row += 1
                    # ======== discrete updates, on this tick's outputs
                    if drv:
                        u_dr[0] = body[1]
                        u_dr[1] = body[0]
                        dr_upd(ts, e0, z_dr, u_dr, P_dr)
                        dc_upd(ts, e0, z_dc, v_body, P_dc)
                    u_srl[0] = rqrl[0]
                    u_srl[1] = wMrl[0]
                    slip_upd(ts, e0, z_srl, u_srl, P_srl)
                    u_srr[0] = rqrr[0]
                    u_srr[1] = wMrr[0]
                    slip_upd(ts, e0, z_srr, u_srr, P_srr)
                    if k == n_steps:
                        return row
                # ============ derivatives of stage s (inputs as they are now)
                u_body[0] = tfl[0]
                u_body[1] = tfr[0]
                u_body[2] = trl[0]
                u_body[3] = trr[0]
                body_der(ts, xs_body, e0, u_body, P_body, k_body[s])
                u_wrl[0] = tdrl[0]
                u_wrl[1] = sb[4]
                u_wrl[2] = trl[0]
                u_wrl[3] = body[4]
                wheel_der(ts, xs_wrl, e0, u_wrl, P_wrl, k_w[s, 0:1])
                u_mrl[0] = rfrl[0]
                u_mrl[1] = wrl[0]
                mot_der(ts, xs_mrl, e0, u_mrl, P_mrl, k_m[s, 0:1])
                u_trl[0] = wrl[0]
                u_trl[1] = body[0]
                u_trl[2] = body[4]
                tyre_der(ts, xs_trl, e0, u_trl, P_trl, k_t[s, 0:1])
                u_wrr[0] = tdrr[0]
                u_wrr[1] = sb[5]
                u_wrr[2] = trr[0]
                u_wrr[3] = body[4]
                wheel_der(ts, xs_wrr, e0, u_wrr, P_wrr, k_w[s, 1:2])
                u_mrr[0] = rfrr[0]
                u_mrr[1] = wrr[0]
                mot_der(ts, xs_mrr, e0, u_mrr, P_mrr, k_m[s, 1:2])
                u_trr[0] = wrr[0]
                u_trr[1] = body[0]
                u_trr[2] = body[4]
                tyre_der(ts, xs_trr, e0, u_trr, P_trr, k_t[s, 1:2])
                u_wfl[1] = sb[2]
                u_wfl[2] = tfl[0]
                u_wfl[3] = body[3]
                wheel_der(ts, xs_wfl, e0, u_wfl, P_wfl, k_w[s, 2:3])
                u_tfl[0] = wfl[0]
                u_tfl[1] = body[0]
                u_tfl[2] = body[3]
                tyre_der(ts, xs_tfl, e0, u_tfl, P_tfl, k_t[s, 2:3])
                u_wfr[1] = sb[3]
                u_wfr[2] = tfr[0]
                u_wfr[3] = body[3]
                wheel_der(ts, xs_wfr, e0, u_wfr, P_wfr, k_w[s, 3:4])
                u_tfr[0] = wfr[0]
                u_tfr[1] = body[0]
                u_tfr[2] = body[3]
                tyre_der(ts, xs_tfr, e0, u_tfr, P_tfr, k_t[s, 3:4])
                bat_der(ts, xs_bat, e0, Pm, P_bat, k_bat[s])
                int_der(ts, xs_en, e0, kwh, P_en, k_en[s])
            for i in range(6):
                x_body[i] = (x_body[i] + b16 * k_body[0, i] + b13 * k_body[1, i]
                             + b13 * k_body[2, i] + b16 * k_body[3, i])
            for i in range(4):
                x_w[i] = (x_w[i] + b16 * k_w[0, i] + b13 * k_w[1, i] + b13 * k_w[2, i]
                          + b16 * k_w[3, i])
                x_t[i] = (x_t[i] + b16 * k_t[0, i] + b13 * k_t[1, i] + b13 * k_t[2, i]
                          + b16 * k_t[3, i])
            for i in range(2):
                x_m[i] = (x_m[i] + b16 * k_m[0, i] + b13 * k_m[1, i] + b13 * k_m[2, i]
                          + b16 * k_m[3, i])
            x_bat[0] = (x_bat[0] + b16 * k_bat[0, 0] + b13 * k_bat[1, 0]
                        + b13 * k_bat[2, 0] + b16 * k_bat[3, 0])
            for i in range(8):
                x_en[i] = (x_en[i] + b16 * k_en[0, i] + b13 * k_en[1, i]
                           + b13 * k_en[2, i] + b16 * k_en[3, i])
        return row

    recs = tuple(blk[n].record() for n in D_BLOCKS)
    x0, z0 = _states(plan, ["car.chassis.body", _W + "rl", _W + "rr", _W + "fl", _W + "fr",
                            "car.motor_rl", "car.motor_rr", _T + "rl", _T + "rr", _T + "fl",
                            _T + "fr", "car.battery", "energy", "car.driver_road",
                            "car.driver_cycle", "car.slip_rl", "car.slip_rr"])
    return hand_detailed, recs, x0, z0
