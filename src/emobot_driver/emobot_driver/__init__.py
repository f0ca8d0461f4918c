"""Hardware driver for the EMOBOT six-wheel robot over a serial line; replaces the simulator."""
