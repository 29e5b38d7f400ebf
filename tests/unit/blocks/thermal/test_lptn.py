"""thermal.lptn: steady state, conservation, exact ZOH vs rk4, stiffness, validation."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from blocksim.blocks.thermal.lptn import (
    LPTN,
    NetworkBuilder,
    build_network,
    thermal_time_constants,
    zoh,
)


def chain_builder() -> NetworkBuilder:
    """a –R1– b =(R2 ∥ R3)= fixed c; dead-end node d –R4– a. Heat at a and d."""
    b = NetworkBuilder()
    b.add_node("a", 100.0).add_node("b", 200.0).add_node("d", 50.0).add_fixed("c", 20.0)
    b.connect("a", "b", 0.5).connect("b", "c", 0.2).connect("c", "b", 0.3).connect("d", "a", 1.0)
    return b.heat_input("a").heat_input("d")


def block(params: dict, name: str = "net") -> LPTN:
    return LPTN(name, LPTN.Params(**params))


def test_steady_state_is_the_series_parallel_hand_calculation(Runner):
    P_a, P_d = 10.0, 4.0
    # hand: all 14 W cross R2 ∥ R3 = 0.12 K/W; 14 W cross R1; only P_d crosses R4
    T_b = 20.0 + (P_a + P_d) * (0.2 * 0.3 / 0.5)
    T_a = T_b + (P_a + P_d) * 0.5
    T_d = T_a + P_d * 1.0
    hand = np.array([T_a, T_b, T_d])
    net = chain_builder().network()
    np.testing.assert_allclose(net.steady_state([P_a, P_d]), hand, rtol=1e-9)
    # the continuous kernel has zero derivative there, the discrete one a fixed point
    cont = Runner(block(chain_builder().params()))
    assert np.max(np.abs(cont.derivative(hand, [P_a, P_d]))) < 1e-12
    disc = Runner(block(chain_builder().params(Ts=2000.0)))
    for _ in range(60):  # 120 000 s ≫ the slowest time constant
        disc.update([P_a, P_d])
    np.testing.assert_allclose(disc.output([P_a, P_d]), hand, rtol=1e-9)


def test_initial_state_is_the_unheated_steady_state_or_T0():
    blk = block(chain_builder().params(Ts=1.0))
    np.testing.assert_array_equal(blk.initial_dstates(), np.full(6, 20.0))
    blk = block(chain_builder().params(T0=[30.0, 25.0, 40.0]))
    np.testing.assert_array_equal(blk.initial_cstates(), [30.0, 25.0, 40.0])
    with pytest.raises(ValueError, match="T0 has 2 values but the network has 3 free nodes"):
        block(chain_builder().params(T0=[1.0, 2.0])).initial_cstates()


def test_energy_conservation_over_a_transient_exact_discretisation(Runner):
    """ΔΣC·T = ∫P dt − ∫Q_out dt, with ∫Q_out from the exactly discretised augmented system."""
    net = chain_builder().network()
    P = np.array([10.0, 4.0])
    q_out = net.G_f.sum(axis=1)  # Q_out = q_out·T − const
    n = net.n
    A_aug = np.zeros((n + 1, n + 1))
    A_aug[:n, :n] = net.A
    A_aug[n, :n] = q_out
    B_aug = np.zeros((n + 1, 3))
    B_aug[:n, :2] = net.B_P
    B_aug[:n, 2] = net.B_f[:, 0]
    B_aug[n, 2] = -net.G_f[:, 0].sum()
    Ts = 7.0
    Ad, Bd = zoh(A_aug, B_aug, Ts)
    w = np.array([*P, 20.0])
    s = np.array([*net.steady_state([0, 0]), 0.0])
    blk = Runner(block(chain_builder().params(Ts=Ts)))
    E0 = net.stored_energy(s[:n])
    for k in range(1, 41):
        s = Ad @ s + Bd @ w
        blk.update(P)
        E_in = P.sum() * k * Ts
        balance = net.stored_energy(s[:n]) - E0 - (E_in - s[n])
        assert abs(balance) < 1e-9 * E_in
        # the block's state follows the same exact solution
        np.testing.assert_allclose(blk.output(P), s[:n], rtol=1e-12)
    assert s[n] > 0.1 * E_in  # a real transient: heat has reached the coolant


def test_discrete_kernel_equals_the_analytic_eigen_solution(Runner):
    net = chain_builder().network()
    P = np.array([10.0, 4.0])
    T0 = np.array([35.0, 22.0, 18.0])
    lam, V = np.linalg.eig(net.A)
    T_ss = net.steady_state(P)
    c = np.linalg.solve(V, T0 - T_ss)
    blk = Runner(block(chain_builder().params(Ts=3.0, T0=T0.tolist())))
    for k in range(1, 30):
        blk.update(P)
        exact = T_ss + (V @ (c * np.exp(lam * 3.0 * k))).real
        np.testing.assert_allclose(blk.output(P), exact, rtol=1e-12)


def test_exact_zoh_and_rk4_agree_at_a_small_step(Runner, integrate_rk4):
    h = 0.05
    P = np.array([10.0, 4.0])
    cont = Runner(block(chain_builder().params()))
    disc = Runner(block(chain_builder().params(Ts=h)))
    xs = integrate_rk4(lambda x: cont.derivative(x, P), cont.x, h, 2000)
    for _ in range(2000):
        disc.update(P)
    assert np.max(np.abs(disc.output(P) - xs[-1])) < 1e-6
    assert np.max(np.abs(xs[-1] - xs[0])) > 5.0  # the temperatures did move


def test_exact_form_is_stable_at_1s_where_explicit_euler_diverges(Runner):
    """A stiff node (τ = 2.5 ms) next to a slow one: Euler at 1 s blows up, ZOH is exact."""
    b = NetworkBuilder().add_node("fast", 0.05).add_node("slow", 500.0).add_fixed("amb", 25.0)
    b.connect("fast", "slow", 0.05).connect("slow", "amb", 0.1).heat_input("fast")
    net = b.network()
    assert thermal_time_constants(net)[-1] < 0.01
    P = np.array([100.0])
    x = net.steady_state([0.0])
    for _ in range(30):
        x = x + 1.0 * net.derivative(x, P)
    assert not np.all(np.abs(x) < 1e6)  # explicit Euler diverged
    blk = Runner(block(b.params(Ts=1.0)))
    lam, V = np.linalg.eig(net.A)
    T_ss = net.steady_state(P)
    c = np.linalg.solve(V, blk.output(P) - T_ss)
    for k in range(1, 301):
        blk.update(P)
        exact = T_ss + (V @ (c * np.exp(lam * k))).real
        np.testing.assert_allclose(blk.output(P), exact, rtol=1e-9)
    for _ in range(1700):
        blk.update(P)
    np.testing.assert_allclose(blk.output(P), T_ss, rtol=1e-9)  # 2000 s ≫ τ = 52 s


def test_time_constants_of_one_and_two_node_networks():
    one = NetworkBuilder().add_node("n", 300.0).add_fixed("f", 0.0).connect("n", "f", 0.2)
    np.testing.assert_allclose(thermal_time_constants(one.network()), [60.0], rtol=1e-12)
    C1, C2, R1, R2 = 10.0, 40.0, 0.5, 2.0  # 1 –R1– 2 –R2– fixed
    two = NetworkBuilder().add_node("1", C1).add_node("2", C2).add_fixed("f", 0.0)
    two.connect("1", "2", R1).connect("2", "f", R2)
    # characteristic polynomial s² + a·s + b of A
    a = 1 / (R1 * C1) + 1 / (R1 * C2) + 1 / (R2 * C2)
    b = 1 / (R1 * C1 * R2 * C2)
    lam = np.array([(-a + np.sqrt(a * a - 4 * b)) / 2, (-a - np.sqrt(a * a - 4 * b)) / 2])
    np.testing.assert_allclose(thermal_time_constants(two.network()), -1 / lam, rtol=1e-12)
    np.testing.assert_allclose(thermal_time_constants(two.network().A), -1 / lam, rtol=1e-9)


def test_fixed_temperatures_as_an_input(Runner):
    params = chain_builder().params(fixed_inputs=True)
    blk = block(params)
    assert [p.name for p in blk.input_ports()] == ["P", "T_fix"]
    run = Runner(blk)
    T_ss = blk.network().steady_state([10.0, 4.0], [50.0])
    assert np.max(np.abs(run.derivative(T_ss, [10.0, 4.0, 50.0]))) < 1e-12
    np.testing.assert_allclose(T_ss - blk.network().steady_state([10.0, 4.0]), 30.0)


def test_ports_widths_and_feedthrough():
    blk = block(chain_builder().params(Ts=0.5))
    assert [(p.name, p.width, p.unit) for p in blk.input_ports()] == [("P", 2, "W")]
    assert [(p.name, p.width, p.unit) for p in blk.output_ports()] == [("T", 3, "degC")]
    assert blk.direct_feedthrough() == {"T": ()}
    assert blk.sample_time().kind == "discrete" and blk.sample_time().period == 0.5
    assert blk.n_cstates() == 0 and blk.n_dstates() == 6
    cont = block(chain_builder().params())
    assert cont.sample_time().kind == "continuous" and cont.n_cstates() == 3
    assert blk.check_widths({"P": 3, "T": 3}) is not None
    assert blk.check_widths({"P": 2, "T": 3}) is None


def good() -> dict:
    return chain_builder().params()


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda p: p["edges"][0].update(R=-0.5), "resistance R of edge 0 .* must be positive"),
        (lambda p: p["edges"][0].update(R=0.0), "must be positive"),
        (lambda p: p["nodes"][1].update(C=0.0), "capacitance C of node 'b' must be positive"),
        (lambda p: p["nodes"][1].update(C=-3.0), "capacitance C of node 'b' must be positive"),
        (lambda p: p["edges"].append({"a": "a", "b": "x", "R": 1.0}), "unknown node 'x'"),
        (lambda p: p["nodes"].append({"name": "b", "C": 1.0}), "'b' is declared twice"),
        (lambda p: p["nodes"].append({"name": "lone", "C": 1.0}), "lone have no path to a fixed"),
        (lambda p: p["nodes"].append({"name": "h", "C": 1.0, "T": 3.0}), "exactly one of C"),
        (lambda p: p["edges"].append({"a": "a", "b": "a", "R": 1.0}), "joins node 'a' to itself"),
        (lambda p: p["heat_inputs"].append("c"), "'c' is a fixed-temperature node"),
        (lambda p: p["heat_inputs"].append("zz"), "heat input 'zz' is not a node"),
        (lambda p: p["heat_inputs"].append("a"), "listed twice"),
        (lambda p: p.update(Ts=-1.0), "Ts must be positive"),
    ],
)
def test_bad_networks_are_clear_errors(change, message):
    params = good()
    change(params)
    with pytest.raises(ValidationError, match=message):
        LPTN.Params(**params)


def test_a_network_without_fixed_node_says_to_add_one():
    with pytest.raises(ValueError, match="add a fixed-temperature node"):
        build_network([{"name": "a", "C": 1.0}, {"name": "b", "C": 1.0}],
                      [{"a": "a", "b": "b", "R": 1.0}], ["a"])
    with pytest.raises(ValueError, match="joins two fixed nodes"):
        build_network([{"name": "a", "C": 1.0}, {"name": "f", "T": 1.0}, {"name": "g", "T": 2.0}],
                      [{"a": "a", "b": "f", "R": 1.0}, {"a": "f", "b": "g", "R": 1.0}], ["a"])


def test_numba_kernels_equal_python(Runner, lptn_compiled, compare_compiled):
    P = np.array([10.0, 4.0])
    for params in (chain_builder().params(Ts=0.7, T0=[40.0, 30.0, 60.0]),
                   chain_builder().params(T0=[40.0, 30.0, 60.0])):
        py = Runner(block(params))
        nb = Runner(block(params), lptn_compiled)
        np.testing.assert_array_equal(nb.output(P), py.output(P))  # at the initial state
        compare_compiled(py, nb, P, np.array([41.0, 29.0, 61.0]))


DIAGRAM = """
blocksim: 1
parameters: {P_w: 14.0}
blocks:
  heat: {type: sources.constant, params: {value: P_w}}
  net:
    type: thermal.lptn
    params:
      nodes:
        - {name: winding, C: 100.0}
        - {name: core, C: 200.0}
        - {name: coolant, T: 20.0}
      edges:
        - {a: winding, b: core, R: 0.5}
        - {a: core, b: coolant, R: 0.12}
      heat_inputs: [winding]
connections: [heat.y -> net.P]
solver: {method: RK45, t_end: 400.0, rtol: 1.0e-10, atol: 1.0e-10}
log: {interval: 10.0, signals: [net.T]}
"""


@pytest.mark.parametrize("form", ["continuous", "discrete"])
def test_yaml_network_through_the_engine_matches_the_exact_solution(tmp_path, form):
    import blocksim

    text = DIAGRAM
    if form == "discrete":
        text = text.replace("heat_inputs: [winding]", "heat_inputs: winding\n      Ts: 10.0")
        text = text.replace("method: RK45, t_end: 400.0, rtol: 1.0e-10, atol: 1.0e-10",
                            "method: rk4, step: 10.0, t_end: 400.0")
    path = tmp_path / "net.yaml"
    path.write_text(text)
    res = blocksim.run(path)
    net = build_network([{"name": "w", "C": 100.0}, {"name": "c", "C": 200.0},
                         {"name": "f", "T": 20.0}],
                        [{"a": "w", "b": "c", "R": 0.5}, {"a": "c", "b": "f", "R": 0.12}], ["w"])
    lam, V = np.linalg.eig(net.A)
    T_ss = net.steady_state([14.0])
    c = np.linalg.solve(V, np.full(2, 20.0) - T_ss)
    exact = T_ss + (V @ (c[:, None] * np.exp(lam[:, None] * res.time[None, :]))).real.T
    tol = 1e-6 if form == "continuous" else 1e-10
    np.testing.assert_allclose(res["net.T"], exact, atol=tol)
    assert res["net.T"][-1, 0] > 25.0
