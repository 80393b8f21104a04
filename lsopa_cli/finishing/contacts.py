"""The finishing's contact step reads the one foot-and-ground model, :mod:`lsopa_cli.body`."""

from ..body import (  # noqa: F401
    CONTACT, ContactParams, Feet, Ground, Leg, _hysteresis, _runs, clean_runs, contact_ground,
    detect_contacts, detect_point_contacts, foot_points, ground_level, horizontal_speed, legs,
    motion_feet, motion_foot_points_cm, planted_clearance, toe_offset,
)
