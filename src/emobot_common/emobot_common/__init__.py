"""Shared contract of the EMOBOT graph: names, robot description, QoS and node helpers."""
