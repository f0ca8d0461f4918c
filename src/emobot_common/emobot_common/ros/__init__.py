"""The ROS 2 plumbing shared by the EMOBOT nodes (this subpackage imports rclpy)."""
