"""Virtual sensors (Active, Food, Home, Distraction) of the EMOBOT sensory upstream."""
