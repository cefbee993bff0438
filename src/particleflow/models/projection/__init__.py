"""How the PPE couples pressure and velocity: its matrix, and the divergence its source sees."""
