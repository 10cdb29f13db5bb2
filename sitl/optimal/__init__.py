"""Optimal-control baseline: direct collocation of the point-mass soaring cycle, solved by CasADi + IPOPT."""
