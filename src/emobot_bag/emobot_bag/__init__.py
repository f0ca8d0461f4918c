"""Records EMOBOT runs to rosbag2-compatible MCAP bags, recovers them and analyses them."""
