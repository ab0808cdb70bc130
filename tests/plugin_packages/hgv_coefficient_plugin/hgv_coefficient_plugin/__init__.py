"""Heating models whose coefficients tests edit, and a study that uses one of them."""
