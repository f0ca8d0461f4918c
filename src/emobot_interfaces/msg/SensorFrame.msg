# One control tick of the robot's raw sensors (topic sensors/frame), all of them at once.
# The same values are on the standard topics of the tick (ir/range_NN as sensor_msgs/Range,
# light/right and light/ceiling as sensor_msgs/Illuminance, odom as nav_msgs/Odometry),
# stamped alike. Units SI (REP 103); frames REP 103 (x forward, y left, z up) and REP 105.

# stamp: t_k, the tick's time (simulated time under the simulator); frame_id: base_link.
std_msgs/Header header

# m. The infrared rangers ir_00 ... ir_NN of the robot description (frames ir_NN_link,
# counter-clockwise from the front): 18 on the EMOBOT robot, 5 on the five-sensor robot;
# float32 as sensor_msgs/Range carries them. REP 117: +inf nothing within the maximum
# range (0.80 m), -inf too close, NaN an invalid reading.
float32[] ranges

# lux. The right-facing light sensor (light_right_link) and the upward one (light_ceiling_link).
float64 light_right
float64 light_ceiling

# Odometry: the pose of base_link in odom (m, m, rad counter-clockwise about z) ...
float64 x
float64 y
float64 yaw
# ... and its twist in base_link: m/s forward (+x), rad/s counter-clockwise about z.
float64 v
float64 omega
