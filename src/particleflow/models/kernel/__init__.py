"""Weight functions w(r, re)."""
