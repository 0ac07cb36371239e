"""Rotor models: the de Laval rotor of paper 000, the FE rotor of paper 001, the Cardan twin-rotor of paper 002."""
