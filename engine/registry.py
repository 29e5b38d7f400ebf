"""Block registry: type name → Block class, filled through entry points.

Every block library, built-in or third-party, declares an entry point in the group
``blocksim.blocks`` whose value is a module; importing that module registers its blocks
with :func:`register`. Two registrations of one type name are an error naming both.
"""

from __future__ import annotations

import difflib
import importlib
from collections.abc import Callable, Iterable
from importlib.metadata import EntryPoint, entry_points

from .block import Block
from .errors import BlocksimError

ENTRY_POINT_GROUP = "blocksim.blocks"

_REGISTRY: dict[str, type[Block]] = {}
_SOURCES: dict[str, str] = {}
_discovered = False
_current_source: str | None = None
_current_module: str | None = None


class RegistryError(BlocksimError):
    """A block library could not be registered."""


def register(type_name: str) -> Callable[[type[Block]], type[Block]]:
    """Class decorator: make ``cls`` available in diagrams as ``type: <type_name>``."""

    def decorate(cls: type[Block]) -> type[Block]:
        # a library importing another while it loads must not claim the other's blocks
        own = _current_module is None or cls.__module__.startswith(_current_module)
        source = (_current_source if own else None) or cls.__module__
        origin = f"{cls.__module__}.{cls.__qualname__} (from {source})"
        if type_name in _REGISTRY and _REGISTRY[type_name] is not cls:
            raise RegistryError(
                f"block type '{type_name}' is registered twice: by {_SOURCES[type_name]} "
                f"and by {origin}. Rename one of them or uninstall one of the plugins."
            )
        cls.type_name = type_name
        _REGISTRY[type_name] = cls
        _SOURCES[type_name] = origin
        return cls

    return decorate


def _load(ep: EntryPoint) -> None:
    global _current_source, _current_module
    dist = getattr(ep.dist, "name", None) or "unknown distribution"
    _current_source = f"entry point '{ep.name}' of {dist}"
    _current_module = ep.value.split(":")[0]
    try:
        ep.load()
    except RegistryError:
        raise
    except Exception as exc:  # a broken plugin must say which one it is
        raise RegistryError(
            f"cannot import block library '{ep.value}' (entry point '{ep.name}' of {dist}): "
            f"{type(exc).__name__}: {exc}"
        ) from exc
    finally:
        _current_source = _current_module = None


def discover(eps: Iterable[EntryPoint] | None = None) -> None:
    """Import every block library declared in the ``blocksim.blocks`` group (once)."""
    global _discovered
    if eps is None:
        if _discovered:
            return
        eps = entry_points(group=ENTRY_POINT_GROUP)
        _discovered = True
    for ep in sorted(eps, key=lambda e: e.name):
        _load(ep)


def import_plugin_modules(modules: Iterable[str]) -> list[str]:
    """Import modules a diagram names (only after the user consented on the CLI)."""
    imported = []
    for name in modules:
        global _current_source
        _current_source = f"plugin module '{name}'"
        try:
            importlib.import_module(name)
        except ImportError as exc:
            raise RegistryError(f"cannot import plugin module '{name}': {exc}") from exc
        finally:
            _current_source = None
        imported.append(name)
    return imported


def get(type_name: str) -> type[Block]:
    """The Block class for ``type_name``, or an error listing close matches."""
    discover()
    try:
        return _REGISTRY[type_name]
    except KeyError:
        close = difflib.get_close_matches(type_name, _REGISTRY, n=3, cutoff=0.5)
        hint = f" Did you mean {', '.join(repr(c) for c in close)}?" if close else ""
        raise RegistryError(
            f"unknown block type '{type_name}'.{hint} `blocksim blocks` lists every type."
        ) from None


def all_types() -> dict[str, type[Block]]:
    discover()
    return dict(sorted(_REGISTRY.items()))


def source_of(type_name: str) -> str:
    discover()
    return _SOURCES[type_name]
