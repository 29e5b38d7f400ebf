import math

import pytest

from blocksim.expr import ExpressionError, evaluate, names_in, resolve_parameters


def test_arithmetic_and_functions():
    assert evaluate("2*pi*f", {"f": 50.0}) == pytest.approx(2 * math.pi * 50)
    assert evaluate("1/m + sqrt(4) - 2**3", {"m": 4.0}) == pytest.approx(0.25 + 2 - 8)
    assert evaluate("-x", {"x": 3.0}) == -3.0
    assert evaluate("max(1, 2, 3)", {}) == 3.0


def test_lists_and_dotted_names():
    assert evaluate("[1, 2*a]", {"a": 2.0}) == [1.0, 4.0]
    assert evaluate("machine.L_d * 2", {"machine.L_d": 0.46e-3}) == pytest.approx(0.92e-3)
    assert evaluate("[1, 2] * k", {"k": 3.0}) == [3.0, 6.0]
    assert names_in("machine.L_d * a + sin(pi)") == {"machine.L_d", "a"}


@pytest.mark.parametrize(
    "text, needle",
    [
        ("__import__('os')", "not allowed"),
        ("open('x')", "function 'open' is not allowed"),
        ("x.__class__", "unknown name 'x.__class__'"),
        ("(lambda: 1)()", "not allowed"),
        ("[i for i in [1]]", "ListComp is not allowed"),
        ("'text'", "only numbers"),
        ("a[0]", "Subscript is not allowed"),
        ("1 +", "not a valid expression"),
    ],
)
def test_forbidden_constructs(text, needle):
    with pytest.raises(ExpressionError) as err:
        evaluate(text, {"a": [1.0]})
    assert needle in str(err.value)


def test_unknown_name_suggests():
    with pytest.raises(ExpressionError, match="Did you mean .tau."):
        evaluate("2*tua", {"tau": 1.0})


def test_parameters_resolve_in_dependency_order():
    values = resolve_parameters({"b": "2*a", "c": "b + a", "a": 1.5})
    assert values == {"a": 1.5, "b": 3.0, "c": 4.5}


def test_circular_parameters():
    with pytest.raises(ExpressionError, match="circle: a, b"):
        resolve_parameters({"a": "b", "b": "a"})


def test_division_by_zero_is_reported():
    with pytest.raises(ExpressionError, match="cannot be evaluated"):
        evaluate("1/x", {"x": 0.0})
