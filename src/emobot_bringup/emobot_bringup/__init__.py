"""Starts the EMOBOT node graph as separate processes and supervises it."""
