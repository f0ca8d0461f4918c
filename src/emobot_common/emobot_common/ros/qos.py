"""QoS profiles of the EMOBOT graph, chosen once, here (docs/interfaces.md).

- sensor streams: publishers reliable (so the recorder can ask for reliable and
  lose nothing), subscribers with the sensor-data profile (REP 2003);
- per-tick pipeline topics between the controller nodes: reliable, volatile;
- "latest state" topics (the selected behaviour): reliable, transient local, depth 1.
"""
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy,
                       qos_profile_sensor_data)

SENSOR_SUB = qos_profile_sensor_data
SENSOR_PUB = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                        reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
PIPELINE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                     reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
