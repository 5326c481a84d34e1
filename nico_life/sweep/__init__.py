"""Sweeps: many runs of one scenario over seeds and a grid of settings, on this machine's cores or
a Ray cluster, resumable, summarised with confidence intervals."""
