"""Registry: entry-point discovery, duplicates naming both sources, broken plugins."""

from __future__ import annotations

import sys
import types
from importlib.metadata import EntryPoint

import pytest

from blocksim import Block, register, registry


def _module(name: str, type_name: str) -> None:
    mod = types.ModuleType(name)
    exec(  # noqa: S102 - test fixture building a throwaway plugin module
        "from blocksim import Block, register\n"
        f"@register({type_name!r})\n"
        "class B(Block):\n    'A test block.'\n",
        mod.__dict__,
    )
    sys.modules[name] = mod


@pytest.fixture
def clean_registry(monkeypatch):
    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))
    monkeypatch.setattr(registry, "_SOURCES", dict(registry._SOURCES))


def test_builtins_come_through_entry_points():
    assert "entry point 'core' of blocksim" in registry.source_of("math.gain")
    # attribution does not depend on which library imported which first
    assert "entry point 'electrical'" in registry.source_of("electrical.pmsm_flux_map")


def test_entry_point_registration(clean_registry, monkeypatch):
    ep = EntryPoint("fake", "fake_plugin_a_mod", "blocksim.blocks")
    monkeypatch.setattr(EntryPoint, "load", lambda self: _module("fake_plugin_a_mod", "fake.one"))
    registry.discover([ep])
    assert registry.get("fake.one").__doc__ == "A test block."
    assert registry.source_of("fake.one").startswith("fake_plugin_a_mod.B")


def test_duplicate_names_both_sources(clean_registry):
    @register("dup.block")
    class First(Block):
        """first"""

    with pytest.raises(registry.RegistryError) as err:

        @register("dup.block")
        class Second(Block):
            """second"""

    msg = str(err.value)
    assert "registered twice" in msg and "First" in msg and "Second" in msg


def test_broken_plugin_says_which(clean_registry, monkeypatch):
    ep = EntryPoint("broken", "no_such_module_xyz", "blocksim.blocks")
    with pytest.raises(registry.RegistryError, match="entry point 'broken'.*no_such_module_xyz"):
        registry.discover([ep])


def test_unknown_type_suggests():
    with pytest.raises(registry.RegistryError, match="Did you mean 'math.gain'"):
        registry.get("math.gian")
