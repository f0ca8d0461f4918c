"""Reproductions of the EMOBOT paper experiments, baselines and benchmarks, on the pure cores."""
