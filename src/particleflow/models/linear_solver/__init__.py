"""Solvers for the pressure Poisson equation."""
