"""Figures (matplotlib, static PNG) of each stage. Library code never forces a backend."""
