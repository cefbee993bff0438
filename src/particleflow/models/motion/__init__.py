"""Prescribed rigid motions of the tank."""
