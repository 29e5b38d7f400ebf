"""The template plugin registers through the entry point and runs in a diagram."""

import subprocess
import sys

import numpy as np

import blocksim
from blocksim import registry


def test_registered_through_entry_point():
    cls = registry.get("template.aero_drag")
    assert "entry point 'template'" in registry.source_of("template.aero_drag")
    assert cls.__module__ == "blocksim_template"


def test_listed_by_cli():
    out = subprocess.run([sys.executable, "-m", "blocksim.cli", "blocks"],
                         capture_output=True, text=True, check=True).stdout
    assert "template.aero_drag" in out


def test_runs_in_a_diagram():
    # thesis vehicle (Table 3.1): C_d 0.3, A 2.168 m²; at 30 m/s F = ½·1.2·0.3·2.168·900
    res = blocksim.run({
        "blocksim": 1,
        "blocks": {
            "v": {"type": "sources.constant", "params": {"value": [30.0]}},
            "drag": {"type": "template.aero_drag", "params": {"C_d": 0.3, "A": 2.168}},
        },
        "connections": ["v.y -> drag.v"],
        "solver": {"method": "euler", "step": 0.1, "t_end": 0.2},
        "log": {"signals": ["drag.F"]},
    })
    np.testing.assert_allclose(res["drag.F"], 0.5 * 1.2 * 0.3 * 2.168 * 900.0, rtol=1e-12)
