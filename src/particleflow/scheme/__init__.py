"""The MPS scheme (its stages) and the simulation that owns the state and runs the pipeline."""
