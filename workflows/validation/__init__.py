"""Validation cases of the SPH solver (DESIGN.md §7): each compares a run with its reference."""
