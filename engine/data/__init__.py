"""Package data: standard drive cycles (see cycles/README.md for provenance)."""
