"""QoS profiles of the EMOBOT graph, chosen once, here (docs/interfaces.md).

- sensor streams: publishers reliable (so the recorder can ask for reliable and
  lose nothing), subscribers with the sensor-data profile (REP 2003);
- per-tick pipeline topics between the controller nodes: reliable, volatile;
- "latest state" topics (the selected behaviour, the arena markers): reliable,
  transient local; readers keep 1 (LATCHED), writers keep a few (LATCHED_PUB).
"""
from rclpy.qos import (
                       DurabilityPolicy,
                       HistoryPolicy,
                       QoSProfile,
                       ReliabilityPolicy,
                       qos_profile_sensor_data,
)

WRITER_DEPTH = 100
"""Samples a reliable writer keeps for a reader that has not acknowledged them yet: at
--speed max (about 200 ticks a wall second) half a second of a recorder starved of CPU
on a loaded machine; with 10 the recorder lost ticks in bursts on every topic."""

LATCHED_WRITER_DEPTH = 10
"""Changes of a latched topic a writer keeps until every reader has them."""

SENSOR_SUB = qos_profile_sensor_data
SENSOR_PUB = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=WRITER_DEPTH,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
PIPELINE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=WRITER_DEPTH,
                      reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
LATCHED_PUB = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=LATCHED_WRITER_DEPTH,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""The writer's side of LATCHED. With depth 1 a change published before a reliable reader
(the recorder, under load) acknowledged the previous one replaced it, and the reader saw a
gap; a late joiner still gets the last LATCHED_WRITER_DEPTH samples in order, and a LATCHED
reader keeps only the newest."""
