"""The six-wheel EMOBOT robot in its arena, simulated with pymunk; publishes the sensor topics
and /clock."""
