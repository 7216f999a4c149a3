"""wavegrity."""
