"""What every part promises: interfaces, particle state, neighbours, registry, pipeline."""
