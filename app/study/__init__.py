"""The Study page of the dashboard: parameter sweeps (``rotorlab.sweep``) as lines and heat maps."""
