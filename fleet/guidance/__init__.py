"""Onboard estimation and control laws (the ``Law`` enum and the compiled laws: ``control``)."""
