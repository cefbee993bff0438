"""Free-surface detectors."""
