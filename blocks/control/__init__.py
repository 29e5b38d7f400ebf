"""Control blocks: FOC current control, speed control, MTPA and field weakening."""

from . import current_control, mtpa, speed_control  # noqa: F401
