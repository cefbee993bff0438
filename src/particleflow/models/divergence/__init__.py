"""Velocity-divergence models."""
