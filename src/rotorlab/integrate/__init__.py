"""Time integrators (Newmark-beta, HHT-alpha)."""
