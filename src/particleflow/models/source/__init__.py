"""Right-hand sides of the pressure Poisson equation."""
