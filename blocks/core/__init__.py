"""Generic blocks: sources, math, linear, discrete, lookup, routing, logic, sinks.

Importing this package registers them (entry point ``core`` of ``blocksim.blocks``).
"""

from . import discrete, linear, logic, lookup, math, routing, sinks, sources  # noqa: F401
