"""rotorlab: numerics for the dynamics of cracked rotors.

Everything in this package is SI (m, kg, s, N, rad) and imports only numpy, scipy, ssqueezepy and numba;
the Panel dashboard lives in ``app/`` and depends on this package, never the other way round.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
