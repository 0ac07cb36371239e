"""Crack mechanics: open-crack local flexibility, cracked cross-sections and breathing models."""
