"""The EMOBOT action-selection matrix, its reinforcement learning and the human trainer reward."""
