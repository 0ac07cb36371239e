"""Analyses: pure ``run_*`` functions returning frozen result dataclasses."""
