"""The drive subsystem (diagrams/subsystems/drive.yaml) as a whole: power balance,
torque tracking, speed mode. Each test instantiates it from a small parent diagram."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import blocksim

DRIVE = str(Path(__file__).parents[2] / "diagrams" / "subsystems" / "drive.yaml")
LINEAR = {
    "machine.type": "electrical.pmsm_linear",
    "machine.flux_map": None,
    "machine.psi_f": 0.064,
    "machine.L_d": 0.46e-3,
    "machine.L_q": 1.3e-3,
}


def _energy_diagram(
    params: dict,
    T_ref: float = 0.0,
    w_ref: float = 0.0,
    t_end: float = 0.05,
    log: list[str] | None = None,
    energies: bool = True,
) -> dict:
    blocks = {
        "T_ref": {"type": "sources.constant", "params": {"value": T_ref}},
        "w_ref": {"type": "sources.step", "params": {"t_step": 0.01, "final": w_ref}},
        "load": {"type": "sources.constant", "params": {"value": 0.0}},
        "drive": {"subsystem": DRIVE, "params": {"k_g": 1.0, "dc_link.ideal": True, **params}},
    }
    connections = ["T_ref.y -> drive.T_ref", "w_ref.y -> drive.w_ref", "load.y -> drive.T_w"]
    if energies:  # ∫P dt inside the run: exact under the solver, whatever the log rate
        blocks.update(
            {
                "p_mech": {"type": "math.product", "params": {"ops": "**"}},
                "powers": {"type": "routing.mux", "params": {"inputs": 4}},
                "energy": {"type": "linear.integrator"},
            }
        )
        connections += [
            "drive.T_e -> p_mech.u1",
            "drive.w_M -> p_mech.u2",
            "drive.P_bat -> powers.u1",
            "p_mech.y -> powers.u2",
            "drive.P_cu -> powers.u3",
            "drive.P_inv_loss -> powers.u4",
            "powers.y -> energy.u",
        ]
    return {
        "blocksim": 1,
        "blocks": blocks,
        "connections": connections,
        "solver": {"method": "rk4", "step": 31.25e-6, "t_end": t_end},
        "log": {
            "interval": 6.25e-5,
            "signals": log
            or [
                "drive.T_e",
                "drive.w_M",
                "drive.i_dq",
                "drive.i_dq_ref",
                *(["energy.y"] if energies else []),
            ],
        },
    }


def drive_run(
    params: dict,
    T_ref: float = 0.0,
    w_ref: float = 0.0,
    t_end: float = 0.05,
    log: list[str] | None = None,
    energies: bool = False,
):
    return blocksim.run(_energy_diagram(params, T_ref, w_ref, t_end, log, energies))


def test_power_balance_at_steady_state():
    # constant-parameter machine held at 300 rad/s by a huge inertia, 50 N·m
    res = drive_run({**LINEAR, "J_total": 1e7, "rotor.w0": 300.0}, T_ref=50.0, energies=True)
    start = np.argmax(res.time >= 0.03 - 1e-9)
    e_bat, e_mech, e_cu, e_inv = res["energy.y"][-1] - res["energy.y"][start]
    duration = res.time[-1] - res.time[start]
    # DC input = mechanical output + copper + inverter losses over 20 ms of steady state
    # (the magnetic energy is constant). Sampled powers alias with the 16 kHz voltage
    # hold (the held αβ voltage meets a rotating current), integrated energies do not.
    assert e_bat == pytest.approx(e_mech + e_cu + e_inv, rel=1e-6)
    # the sampled torque is exactly 50 N·m; inside each PWM period the held voltage makes
    # the currents ripple, so the mean torque is a little lower (−0.013 % here)
    assert e_mech == pytest.approx(50.0 * 300.0 * duration, rel=1e-3)
    # MTPA currents of the controller's model produce the torque of the same model
    id_, iq = res["drive.i_dq"][-1]
    torque = 1.5 * 4 * (0.064 * iq + (0.46e-3 - 1.3e-3) * id_ * iq)
    assert torque == pytest.approx(50.0, rel=1e-4)


def test_speed_mode_follows_a_speed_step():
    # speed loop tuned for 150 rad/s on J = J_m; a 10 rad/s step at 10 ms
    res = drive_run({**LINEAR, "J_total": 0.018, "speed_mode": 1}, w_ref=10.0, t_end=0.08)
    t, w = res.time, res["drive.w_M"]
    assert abs(w[-1] - 10.0) < 0.02  # no steady-state error after 70 ms
    t63 = t[np.argmax(w >= 6.32)] - 0.01
    assert t63 == pytest.approx(1 / 150.0, rel=0.25)  # bandwidth ≈ 150 rad/s


def test_flux_map_machine_torque_differs_from_the_controller_model():
    # the shipped saturating map: the no-load controller model overestimates torque
    res = drive_run({"J_total": 1e7, "rotor.w0": 100.0}, T_ref=150.0)
    t_e = res["drive.T_e"][-1]
    assert 100.0 < t_e < 150.0  # saturation: less torque than the reference


def test_field_weakening_follows_the_capability_curve():
    from blocksim.blocks.control.mtpa import capability_curve

    w = 6000 * np.pi / 30  # rad/s, above base speed at 360 V
    res = drive_run(
        {**LINEAR, "J_total": 1e7, "rotor.w0": w},
        T_ref=190.0,
        t_end=0.03,
        log=["drive.T_e", "drive.inverter.v_ab", "drive.v_dc"],
    )
    machine = {"p": 4, "R_s": 0.0267, "psi_f": 0.064, "L_d": 0.46e-3, "L_q": 1.3e-3}
    t_cap, _ = capability_curve(machine, 223.62, 360.0, np.array([w]), margin=0.95)
    assert 0.0 < t_cap[0] < 190.0  # the reference is out of reach: the limit decides
    assert res["drive.T_e"][-1] == pytest.approx(t_cap[0], rel=0.02)
    v = np.hypot(*res["drive.inverter.v_ab"].T)
    assert np.all(v <= 360.0 / np.sqrt(3) * (1 + 1e-12))


def test_switching_inverter_agrees_with_average_model():
    h = 62.5e-6 / 40  # 40 steps per PWM period
    common = {**LINEAR, "J_total": 1e7, "rotor.w0": 300.0}
    runs = {}
    for name, extra in (
        ("average", {}),
        ("switching", {"inverter.type": "electrical.inverter_svpwm", "inverter.pwm_window": h}),
    ):
        res = blocksim.run(
            _energy_diagram({**common, **extra}, T_ref=50.0), solver={"step": h}, t_end=0.012
        )
        start = np.argmax(res.time >= 0.004 - 1e-9)
        runs[name] = (res["energy.y"][-1] - res["energy.y"][start]) / (
            res.time[-1] - res.time[start]
        )
    p_bat_avg, p_mech_avg = runs["average"][:2]
    p_bat_sw, p_mech_sw = runs["switching"][:2]
    assert p_mech_sw == pytest.approx(p_mech_avg, rel=1e-3)  # mean torque (1.1e-5 measured)
    assert p_bat_sw == pytest.approx(p_bat_avg, rel=1e-3)  # mean DC power (1.1e-5 measured)
