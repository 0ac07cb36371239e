"""rotorlab's Panel app: widgets bound to the numerics of :mod:`rotorlab`, and plots of their results.

Everything here is presentation. Display units (rpm, mm) exist only in this package and are converted in
:mod:`app.units`; the numerics in ``src/rotorlab`` are SI only.
"""
