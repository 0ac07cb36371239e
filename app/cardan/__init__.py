"""Dashboard page of the Cardan twin-rotor in a viscous fluid and its signal analysis (paper 002).

``forms`` turns display-unit controls into frozen SI settings, ``compute`` runs and caches the simulation and the
signal analyses, ``plots`` turns their results into HoloViews elements in display units, and ``page`` assembles
:class:`app.cardan.page.CardanPage`.
"""
