"""Backends that execute a Plan: ``python`` (reference interpreter) and ``numba``."""
