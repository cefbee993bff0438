"""Analyses: of the discretisation itself (lattice stiffness of the pair forces), of a sloshing
run (its natural frequency), and of any run folder (the metrics a study compares)."""
