"""Sink blocks: ends of signals.

| block             | inputs | outputs | operation                                    |
|-------------------|--------|---------|----------------------------------------------|
| sinks.terminator  | u      | –       | none: marks an output as deliberately unused |

Signals are logged by the diagram's ``log:`` section, not by sink blocks.
"""

from __future__ import annotations

from blocksim import Block, BlockParams, Port, register


def terminator_output(t, x, z, u, p, y):
    return


@register("sinks.terminator")
class Terminator(Block):
    """Terminator: takes one signal of any width and unit and does nothing with it.

    Connect an output you do not use to a terminator to say so (and to silence an
    unconnected-output note).
    """

    class Params(BlockParams):
        pass

    inputs = (Port("u", None, description="signal to end"),)
    outputs = ()
    feedthrough = {}

    output = staticmethod(terminator_output)
