"""The Equivalent Camera Array (ECA) toolkit for light-field cameras.

Mignard-Debise, Restrepo, Ihrke, "A Unifying First-Order Model for
Light-Field Cameras: The Equivalent Camera Array", IEEE TCI 2017.

A camera description (a micro-lens camera or a general design) is validated
into a :class:`Description`; ``build()`` gives its :class:`Eca`, whose
tables are dicts of NumPy arrays keyed by the ``eca`` command's CSV column
names, so that a CSV file and an array mean the same. Lengths are in mm,
angles in degrees (``_deg``) or radians (``_rad``) as the names say. An
undefined value (an empty CSV cell) is NaN; infinities are ``±inf``.

>>> import eca
>>> cam = eca.Description.from_preset("bishop-focused").build()
>>> len(cam)
273
>>> float(cam.cameras(columns=["center_z_mm"])["center_z_mm"][0])
500.0
"""

from ._eca import (
    ConfigError,
    Description,
    Eca,
    __version__,
    fit,
    keys,
    lens,
    presets,
    simulate_rays,
)

__all__ = [
    "ConfigError",
    "Description",
    "Eca",
    "__version__",
    "fit",
    "keys",
    "lens",
    "presets",
    "simulate_rays",
]
