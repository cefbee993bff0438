"""Laplacian models (also give the PPE matrix)."""
