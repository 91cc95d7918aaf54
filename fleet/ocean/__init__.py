"""The ocean: seafloor bathymetry (and, with issue 6, shared currents)."""
