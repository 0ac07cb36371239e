"""Finite elements: shaft, disk, bearing, cracked shaft element and fluid forces."""
