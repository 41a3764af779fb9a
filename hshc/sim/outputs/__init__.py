"""Outputs read from a run's result: tables, plots, media, MCAP, the replay page."""
