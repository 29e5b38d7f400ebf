"""core.math: analytical values through the kernels (plain and numba-compiled), errors, widths."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

import blocksim
from blocksim import SampleTime
from blocksim.blocks.core import math as m

# fixtures from conftest.py: build, outputs, update (kernels run plain and numba-compiled, compared)


# --- gain ------------------------------------------------------------------------------
def test_gain_scalar_and_elementwise(build, outputs):
    b = build(m.Gain, {"u": 3}, k=2.5)
    assert b.widths["y"] == 3
    np.testing.assert_array_equal(outputs(b, [1.0, -2.0, 4.0]), [2.5, -5.0, 10.0])
    b = build(m.Gain, {"u": 2}, k=[2.0, -3.0])
    np.testing.assert_array_equal(outputs(b, [1.5, 2.0]), [3.0, -6.0])


def test_gain_width_error():
    b = m.Gain("g", m.Gain.Params(k=[1.0, 2.0]))
    assert "k has 2 elements but input u has width 3" in b.check_widths({"u": 3, "y": 3})


# --- sum -------------------------------------------------------------------------------
def test_sum_signs_ports_and_values(build, outputs):
    b = build(m.Sum, {"u1": 2, "u2": 2, "u3": 2}, signs="+-+")
    assert [p.name for p in b.input_ports()] == ["u1", "u2", "u3"]
    assert b.widths["y"] == 2
    y = outputs(b, [1.0, 2.0, 10.0, 20.0, 100.0, 200.0])
    np.testing.assert_array_equal(y, [1 - 10 + 100, 2 - 20 + 200])


def test_sum_single_sign_reduces_over_elements(build, outputs):
    b = build(m.Sum, {"u1": 4}, signs="-")
    assert b.widths["y"] == 1
    np.testing.assert_array_equal(outputs(b, [1.0, 2.0, 3.0, 4.5]), [-10.5])


def test_sum_width_inference_waits_and_checks():
    b = m.Sum("s", m.Sum.Params(signs="++"))
    assert b.infer_output_widths({}) == {}
    assert b.infer_output_widths({"u2": 3}) == {"y": 3}
    assert b.infer_output_widths({"u1": 3, "u2": 3}) == {"y": 3}
    assert "share one width" in b.check_widths({"u1": 3, "u2": 2, "y": 3})


@pytest.mark.parametrize("signs", ["", "+*", "1-", "+ -"])
def test_sum_bad_signs(signs):
    with pytest.raises(ValidationError, match="signs must be a non-empty string of"):
        m.Sum.Params(signs=signs)


# --- product ---------------------------------------------------------------------------
def test_product_multiply_divide(build, outputs):
    b = build(m.Product, {"u1": 2, "u2": 2, "u3": 2}, ops="**/")
    y = outputs(b, [2.0, -3.0, 5.0, 7.0, 4.0, 0.5])
    np.testing.assert_allclose(y, [2 * 5 / 4, -3 * 7 / 0.5], rtol=1e-15)


def test_product_division_by_zero_is_ieee_not_an_exception(build, outputs):
    b = build(m.Product, {"u1": 3, "u2": 3}, ops="*/")
    y = outputs(b, [1.0, -2.0, 0.0, 0.0, 0.0, 0.0])
    assert y[0] == math.inf and y[1] == -math.inf and math.isnan(y[2])


def test_product_single_op_reduces(build, outputs):
    b = build(m.Product, {"u1": 3}, ops="*")
    assert b.widths["y"] == 1
    np.testing.assert_allclose(outputs(b, [2.0, 3.0, -4.0]), [-24.0])
    b = build(m.Product, {"u1": 2}, ops="/")
    np.testing.assert_allclose(outputs(b, [2.0, 4.0]), [0.125])


def test_product_bad_ops():
    with pytest.raises(ValidationError, match="ops must be a non-empty string of"):
        m.Product.Params(ops="*+")


# --- abs, sign -------------------------------------------------------------------------
def test_abs_and_sign(build, outputs):
    u = [-2.5, 0.0, 3.0, math.nan]
    b = build(m.Abs, {"u": 4})
    y = outputs(b, u)
    np.testing.assert_array_equal(y[:3], [2.5, 0.0, 3.0])
    assert math.isnan(y[3])
    b = build(m.Sign, {"u": 4})
    y = outputs(b, u)
    np.testing.assert_array_equal(y[:3], [-1.0, 0.0, 1.0])
    assert math.isnan(y[3])


# --- minmax ----------------------------------------------------------------------------
def test_minmax_over_inputs_elementwise(build, outputs):
    u = [1.0, 5.0, 4.0, 2.0, -3.0, 9.0]  # u1 = [1, 5], u2 = [4, 2], u3 = [-3, 9]
    b = build(m.MinMax, {"u1": 2, "u2": 2, "u3": 2}, op="max", n=3)
    np.testing.assert_array_equal(outputs(b, u), [4.0, 9.0])
    b = build(m.MinMax, {"u1": 2, "u2": 2, "u3": 2}, op="min", n=3)
    np.testing.assert_array_equal(outputs(b, u), [-3.0, 2.0])


def test_minmax_over_elements_of_one_input(build, outputs):
    b = build(m.MinMax, {"u1": 4}, op="min", n=1)
    assert b.widths["y"] == 1 and [p.name for p in b.input_ports()] == ["u1"]
    np.testing.assert_array_equal(outputs(b, [3.0, -1.0, 7.0, 0.0]), [-1.0])


def test_minmax_bad_params():
    with pytest.raises(ValidationError, match="min"):
        m.MinMax.Params(op="mean")
    with pytest.raises(ValidationError, match="greater than or equal to 1"):
        m.MinMax.Params(n=0)


# --- saturation, dead zone -------------------------------------------------------------
def test_saturation_scalar_and_per_element(build, outputs):
    b = build(m.Saturation, {"u": 3}, lower=-1.0, upper=2.0)
    np.testing.assert_array_equal(outputs(b, [-5.0, 0.5, 7.0]), [-1.0, 0.5, 2.0])
    b = build(m.Saturation, {"u": 2}, lower=[0.0, -10.0], upper=[1.0, 10.0])
    np.testing.assert_array_equal(outputs(b, [3.0, -20.0]), [1.0, -10.0])
    b = build(m.Saturation, {"u": 3}, lower=None, upper=[1.0, 2.0, 3.0])  # one-sided
    np.testing.assert_array_equal(outputs(b, [-1e300, 5.0, 2.5]), [-1e300, 2.0, 2.5])


def test_saturation_errors():
    with pytest.raises(ValidationError, match=r"lower must be <= upper, but lower = 3 > upper = 1"):
        m.Saturation.Params(lower=3.0, upper=1.0)
    with pytest.raises(ValidationError, match=r"\(element 1\)"):
        m.Saturation.Params(lower=[0.0, 5.0], upper=[1.0, 2.0])
    with pytest.raises(ValidationError, match="same number of elements"):
        m.Saturation.Params(lower=[0.0, 0.0], upper=[1.0, 2.0, 3.0])
    with pytest.raises(ValidationError, match="upper"):
        m.Saturation.Params(lower=0.0)  # both sides must be given (null: unlimited)
    b = m.Saturation("s", m.Saturation.Params(lower=[0.0, 0.0], upper=1.0))
    assert "lower has 2 elements but input u has width 3" in b.check_widths({"u": 3, "y": 3})


def test_dead_zone_is_u_minus_its_saturation(build, outputs):
    b = build(m.DeadZone, {"u": 7}, start=-0.5, end=1.0)
    u = np.array([-3.0, -0.5, -0.2, 0.0, 0.9, 1.0, 4.0])
    np.testing.assert_allclose(outputs(b, u), u - np.clip(u, -0.5, 1.0), rtol=0, atol=0)
    with pytest.raises(ValidationError, match="start must be <= end"):
        m.DeadZone.Params(start=1.0, end=0.0)


# --- rate limiter ----------------------------------------------------------------------
@pytest.fixture(scope="module")
def run_rate_limiter(step_through):
    def held_output_is_state(y, z):
        np.testing.assert_array_equal(z[:-1], y)  # held output = stored state

    return lambda b, u_seq: step_through(b, u_seq, held_output_is_state)


def test_rate_limiter_slews_a_step_at_the_given_rates(build, run_rate_limiter):
    Ts = 0.01
    b = build(m.RateLimiter, {"u": 1}, rising=50.0, falling=-20.0, Ts=Ts, y0=0.0)
    assert b.sample_time() == SampleTime.discrete(Ts)
    assert b.direct_feedthrough() == {"y": ("u",)}
    u = [[2.0]] * 6 + [[-1.0]] * 20
    y = run_rate_limiter(b, u)[:, 0]
    # rise of 50 /s · 0.01 s = 0.5 per sample up to 2, then fall of 0.2 per sample to -1
    rise = np.minimum(0.5 * np.arange(1, 7), 2.0)
    np.testing.assert_allclose(y[:6], rise, rtol=1e-12)
    fall = np.maximum(2.0 - 0.2 * np.arange(1, 21), -1.0)
    np.testing.assert_allclose(y[6:], fall, rtol=1e-12, atol=1e-12)


def test_rate_limiter_passes_first_sample_without_y0_and_is_per_element(build, run_rate_limiter):
    b = build(m.RateLimiter, {"u": 2}, rising=1.0, falling=-1.0, Ts=0.1)
    assert b.n_dstates() == 3
    y = run_rate_limiter(b, [[5.0, -5.0], [10.0, -10.0], [10.0, -10.0]])
    np.testing.assert_allclose(y, [[5.0, -5.0], [5.1, -5.1], [5.2, -5.2]], rtol=1e-12)


def test_rate_limiter_errors():
    with pytest.raises(ValidationError, match="write it with a minus sign, e.g. falling: -2"):
        m.RateLimiter.Params(rising=1.0, falling=2.0, Ts=1e-3)
    with pytest.raises(ValidationError, match="Ts"):
        m.RateLimiter.Params(rising=1.0, falling=-1.0)
    with pytest.raises(ValidationError, match="rising"):
        m.RateLimiter.Params(rising=0.0, falling=-1.0, Ts=1e-3)
    b = m.RateLimiter("r", m.RateLimiter.Params(rising=1, falling=-1, Ts=1, y0=[0.0, 1.0]))
    assert "y0 has 2 elements" in b.check_widths({"u": 3, "y": 3})


# --- function --------------------------------------------------------------------------
REFERENCE = {
    "sin": math.sin, "cos": math.cos, "tan": math.tan, "asin": math.asin, "acos": math.acos,
    "atan": math.atan, "sinh": math.sinh, "cosh": math.cosh, "tanh": math.tanh,
    "asinh": math.asinh, "acosh": math.acosh, "atanh": math.atanh, "exp": math.exp,
    "log": math.log, "log10": math.log10, "log2": math.log2, "sqrt": math.sqrt,
    "cbrt": lambda v: math.copysign(abs(v) ** (1 / 3), v), "square": lambda v: v * v,
    "cube": lambda v: v**3, "reciprocal": lambda v: 1 / v, "floor": math.floor,
    "ceil": math.ceil, "round": lambda v: math.copysign(math.floor(abs(v) + 0.5), v),
}  # fmt: skip
DOMAIN = {"asin": [-0.9, 0.3, 1.0], "acos": [-1.0, 0.2, 0.7], "acosh": [1.0, 1.5, 20.0],
          "atanh": [-0.5, 0.0, 0.99], "log": [0.1, 1.0, 50.0], "log10": [1e-3, 2.0, 1e5],
          "log2": [0.25, 3.0, 1024.0], "sqrt": [0.0, 2.0, 1e6]}  # fmt: skip


def test_function_list_is_complete():
    assert set(REFERENCE) == set(m.FUNCTIONS)


@pytest.mark.parametrize("name", m.FUNCTIONS)
def test_function_matches_math(name, build, outputs):
    u = DOMAIN.get(name, [-2.5, -0.4, 0.3, 1.7, 2.5])
    b = build(m.Function, {"u": len(u)}, function=name)
    np.testing.assert_allclose(outputs(b, u), [REFERENCE[name](v) for v in u], rtol=1e-14)


def test_function_exact_values_and_domain_edges(build, outputs):
    cases = {
        "cbrt": ([-27.0, 8.0, 0.0], [-3.0, 2.0, 0.0]),
        "round": ([2.5, -2.5, 0.49], [3.0, -3.0, 0.0]),
        "log": ([0.0, -1.0], [-math.inf, math.nan]),
        "sqrt": ([-4.0], [math.nan]),
        "asin": ([1.5], [math.nan]),
        "atanh": ([1.0, -1.0, 2.0], [math.inf, -math.inf, math.nan]),
        "exp": ([1000.0, -1000.0], [math.inf, 0.0]),
        "cosh": ([-800.0], [math.inf]),
        "sinh": ([-800.0], [-math.inf]),
        "reciprocal": ([0.0, -0.0, 4.0], [math.inf, -math.inf, 0.25]),
        "floor": ([1e300, -0.5], [1e300, -1.0]),
    }
    for name, (u, expected) in cases.items():
        b = build(m.Function, {"u": len(u)}, function=name)
        np.testing.assert_array_equal(outputs(b, u), expected, err_msg=name)


def test_function_unknown_name_lists_choices():
    with pytest.raises(ValidationError, match="'sin', 'cos'"):
        m.Function.Params(function="sine")


# --- atan2 -----------------------------------------------------------------------------
def test_atan2_four_quadrants(build, outputs):
    ang = np.array([0.3, 2.0, -2.9, -0.7, math.pi])
    b = build(m.Atan2, {"u1": 5, "u2": 5})
    y = outputs(b, np.concatenate([2.0 * np.sin(ang), 2.0 * np.cos(ang)]))
    np.testing.assert_allclose(y, np.arctan2(np.sin(ang), np.cos(ang)), rtol=1e-14)
    assert b.output_ports()[0].unit == "rad"


# --- engine level ----------------------------------------------------------------------
def test_sum_gain_feedback_loop_is_a_first_order_lag():
    """y' = K·(r − y) with a step r: y = r·(1 − exp(−K t)); sum and gain inside a loop."""
    K, h = 4.0, 1e-3
    diagram = {
        "blocksim": 1,
        "blocks": {
            "r": {"type": "sources.step", "params": {"t_step": 0.0, "final": 2.0}},
            "err": {"type": "math.sum", "params": {"signs": "+-"}},
            "k": {"type": "math.gain", "params": {"k": K}},
            "int": {"type": "linear.integrator"},
        },
        "connections": ["r.y -> err.u1", "int.y -> err.u2", "err.y -> k.u", "k.y -> int.u"],
        "solver": {"method": "rk4", "step": h, "t_end": 1.0},
    }
    res = blocksim.run(diagram)
    y = res["int.y"]
    np.testing.assert_allclose(y, 2.0 * (1.0 - np.exp(-K * res.time)), atol=1e-9)
    np.testing.assert_allclose(res["err.y"], 2.0 - y, atol=1e-12)


def test_rate_limiter_at_the_base_step_through_the_engine():
    """A step of 3 at t = 0.1 s through a 10 /s rate limiter: y = 10·(t − 0.1 + Ts), ≤ 3."""
    diagram = {
        "blocksim": 1,
        "parameters": {"Ts": "1e-3"},
        "blocks": {
            "u": {"type": "sources.step", "params": {"t_step": 0.1, "final": 3.0}},
            "rl": {"type": "math.rate_limiter",
                   "params": {"rising": 10.0, "falling": -10.0, "Ts": "Ts"}},
        },
        "connections": ["u.y -> rl.u"],
        "solver": {"method": "rk4", "step": 1e-3, "t_end": 0.5},
    }
    res = blocksim.run(diagram)
    t = res.time
    expected = np.clip(10.0 * (t - 0.1 + 1e-3), 0.0, 3.0) * (t >= 0.1 - 1e-12)
    np.testing.assert_allclose(res["rl.y"], expected, atol=1e-9)


# --- all-'+' sums and all-'*' products: the specialized kernels give the same bits -----
_EDGE = [0.0, -0.0, 1.0, -1.0, 1e308, -1e308, 5e-324, math.inf, -math.inf, math.nan, 0.1, 3.0]


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.tobytes() == b.tobytes()


@pytest.mark.parametrize("n, w", [(2, 1), (4, 1), (3, 2)])
def test_all_plus_sum_and_all_times_product_kernels_are_the_general_ones(n, w):
    rng = np.random.default_rng(n * 10 + w)
    pool = np.array(_EDGE + list(rng.normal(size=20) * 10.0 ** rng.integers(-5, 5, 20)))
    s = m.Sum("s", m.Sum.Params(signs="+" * n))
    p = m.Product("p", m.Product.Params(ops="*" * n))
    assert s.output is m.sum_plus_output and p.output is m.product_times_output
    assert m.Sum("s", m.Sum.Params(signs="+-")).output is m.sum_output
    assert m.Product("p", m.Product.Params(ops="*/")).output is m.product_output
    srec, prec = s.record(), p.record()
    for _ in range(300):
        u = rng.choice(pool, n * w)
        y_fast, y_general = np.zeros(w), np.zeros(w)
        with np.errstate(all="ignore"):
            m.sum_plus_output(0.0, None, None, u, srec, y_fast)
            m.sum_output(0.0, None, None, u, srec, y_general)
        assert _same_bits(y_fast, y_general), u
        with np.errstate(all="ignore"):
            m.product_times_output(0.0, None, None, u, prec, y_fast)
            m.product_output(0.0, None, None, u, prec, y_general)
        assert _same_bits(y_fast, y_general), u
