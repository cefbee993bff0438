"""Analyses of the discretisation itself (no time stepping): lattice stiffness of the pair forces."""
