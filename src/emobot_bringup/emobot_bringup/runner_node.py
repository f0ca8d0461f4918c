"""The runner's own rclpy context, on the run's domain.

The runner holds a few rclpy nodes of its own (the status line, the parts of a split graph),
never spun in between: each look takes what has arrived. They get a context of their own with no
signal handlers (SIGINT stays the runner's) and no log files (the runner's messages are its
report lines).
"""
import os

import rclpy

ROS_ENVIRONMENT = ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_LOG_DIR')


def runner_context(env: dict) -> rclpy.Context:
    """An initialised context on env's domain and discovery range (set in this process's
    environment, where the RMW reads them)."""
    os.environ.update({key: env[key] for key in ROS_ENVIRONMENT if key in env})
    context = rclpy.Context()
    # (rclpy installs its signal handlers only for its default context.)
    rclpy.init(args=['run', '--ros-args', '--disable-external-lib-logs'], context=context,
               domain_id=int(env['ROS_DOMAIN_ID']))
    return context
