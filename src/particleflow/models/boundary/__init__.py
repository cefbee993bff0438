"""Wall representations."""
