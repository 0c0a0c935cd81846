"""Figures (matplotlib, static PNG/PDF/SVG) of each stage. Library code never chooses or changes
matplotlib's backend: figures are made with ``plots.mpl.figure`` (no pyplot) and written whole or
not at all by ``plots.mpl.save``."""
