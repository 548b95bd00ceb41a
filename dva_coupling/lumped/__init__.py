"""Lumped-DVA cases of seeds 000, 001 and 002 (reduced modules)."""
