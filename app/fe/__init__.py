"""The finite-element rotor page of the app (paper 001): forms, cached computations, plots and the page."""
