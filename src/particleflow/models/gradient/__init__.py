"""Pressure-gradient models."""
