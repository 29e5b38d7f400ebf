"""Block documentation from registry metadata (``blocksim blocks``, docs/blocks.md)."""

from __future__ import annotations

import inspect
from typing import Any

from pydantic_core import PydanticUndefined

from . import registry
from .block import Block, Port, param_unit


def _ports_rows(ports: tuple[Port, ...]) -> list[str]:
    rows = []
    for p in ports:
        width = "inherited" if p.width is None else str(p.width)
        rows.append(f"| `{p.name}` | {width} | {p.unit or 'any'} | {p.description} |")
    return rows


def _default(value: Any) -> str:
    if value is PydanticUndefined:
        return "**required**"
    return f"`{value!r}`"


def _type_name(annotation: Any) -> str:
    text = getattr(annotation, "__name__", None) or str(annotation)
    return text.replace("typing.", "").replace("pathlib.", "").replace("|", "\\|")


def block_markdown(cls: type[Block]) -> str:
    """One block's reference section: summary, docstring, ports, parameters."""
    doc = inspect.cleandoc(cls.__doc__ or "(no documentation)")
    lines = [f"### `{cls.type_name}`", "", doc, ""]
    ins, outs = cls.inputs, cls.outputs
    if ins or outs:
        lines += ["| port | width | unit | meaning |", "|---|---|---|---|"]
        lines += [r.replace("| `", "| in `", 1) for r in _ports_rows(ins)]
        lines += [r.replace("| `", "| out `", 1) for r in _ports_rows(outs)]
        lines.append("")
    else:
        lines += ["Ports depend on the parameters (see above).", ""]
    fields = cls.Params.model_fields
    if fields:
        lines += ["| parameter | type | default | unit | meaning |", "|---|---|---|---|---|"]
        for name, info in fields.items():
            unit = param_unit(cls.Params, name) or ""
            lines.append(
                f"| `{name}` | {_type_name(info.annotation)} | {_default(info.default)} "
                f"| {unit} | {info.description or ''} |"
            )
        lines.append("")
    lines.append(f"*Source: {registry.source_of(cls.type_name)}*")
    lines.append("")
    return "\n".join(lines)


def reference_markdown(include_plugins: bool = False) -> str:
    """The block reference, grouped by library prefix (``math.``, ``electrical.``).

    Built-in blocks only, unless ``include_plugins``: installed plugins must not make the
    shipped docs/blocks.md differ from machine to machine.
    """
    types = {name: cls for name, cls in registry.all_types().items()
             if include_plugins or cls.__module__.startswith("blocksim.")}
    out = [
        "# Block reference",
        "",
        "Generated from the registry metadata by `blocksim docs -o docs/blocks.md`; "
        "a test fails when this file is stale. Do not edit by hand.",
        "",
    ]
    groups: dict[str, list[type[Block]]] = {}
    for name, cls in types.items():
        groups.setdefault(name.split(".")[0], []).append(cls)
    for group, classes in groups.items():
        out.append(f"## {group}")
        out.append("")
        out += [f"- `{c.type_name}`: {c.summary()}" for c in classes]
        out.append("")
        out += [block_markdown(c) for c in classes]
    return "\n".join(out).rstrip() + "\n"
