"""Electrical blocks: PMSM models, frame transforms, inverter, DC link."""

from . import dc_link, device_losses, flux_map, inverter, pmsm, transforms  # noqa: F401
