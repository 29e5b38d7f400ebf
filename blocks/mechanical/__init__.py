"""Mechanical blocks: rotor mechanics, gearbox."""

from . import gearbox, mechanics  # noqa: F401
