"""The pressure of the free-surface particles in the PPE."""
