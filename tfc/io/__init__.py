"""Readers, writers and plots of run records, input files and reports (the edges of tfc: display units, files)."""
