"""Plants the SITL world can fly: the paper's point mass and the JSBSim albatross glider.

Both implement ``sitl.plants.base.Plant``: ``step(bank_command)`` advances one physics
step, ``state()`` returns a ``VehicleState`` in SI units and the paper's frame.
"""
