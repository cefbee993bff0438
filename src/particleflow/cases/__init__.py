"""What a case is made of: geometry, probes."""
