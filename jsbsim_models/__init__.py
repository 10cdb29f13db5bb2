"""JSBSim aircraft definitions of this project, loaded from this folder (never a system JSBSim root).

The constants live in ``jsbsim_models.root`` so they import even where an editable
install maps this package as a namespace package (its ``__init__`` then never runs).
"""

from jsbsim_models.root import ALBATROSS, ROOT, aircraft_file

__all__ = ["ALBATROSS", "ROOT", "aircraft_file"]
