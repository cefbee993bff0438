"""Case files in; run folders out."""
