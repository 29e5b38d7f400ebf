"""Exceptions a user can act on. The CLI prints them without a traceback."""

from __future__ import annotations

from dataclasses import dataclass


class BlocksimError(Exception):
    """Base of every error blocksim reports to a user."""

    exit_code = 2


@dataclass(frozen=True)
class Location:
    """Where a problem is: a file and line, and/or a block and port."""

    file: str | None = None
    line: int | None = None
    block: str | None = None
    port: str | None = None

    def __str__(self) -> str:
        parts = []
        if self.file:
            parts.append(f"{self.file}:{self.line}" if self.line else self.file)
        if self.block:
            parts.append(f"block '{self.block}'" + (f", port '{self.port}'" if self.port else ""))
        return ", ".join(parts)


@dataclass(frozen=True)
class Diagnostic:
    message: str
    where: Location = Location()

    def __str__(self) -> str:
        loc = str(self.where)
        return f"{loc}: {self.message}" if loc else self.message


class DiagramError(BlocksimError):
    """One or more problems in a diagram; all are reported at once."""

    def __init__(
        self, diagnostics: list[Diagnostic] | Diagnostic | str, where: Location | None = None
    ):
        if isinstance(diagnostics, str):
            diagnostics = [Diagnostic(diagnostics, where or Location())]
        elif isinstance(diagnostics, Diagnostic):
            diagnostics = [diagnostics]
        self.diagnostics = list(diagnostics)
        super().__init__("\n".join(str(d) for d in self.diagnostics))


class SimulationError(BlocksimError):
    """A run stopped part-way; ``t`` and ``block`` say where."""

    exit_code = 3

    def __init__(self, message: str, t: float | None = None, block: str | None = None):
        self.t = t
        self.block = block
        super().__init__(message)
