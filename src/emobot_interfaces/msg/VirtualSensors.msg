# The four binary virtual sensors of one tick (topic virtual/state), paper section 4.2, and the
# continuous level behind each. Each is also on virtual/<name> (std_msgs/Bool) and
# virtual/<name>_level (std_msgs/Float32) for plotting tools.

# stamp: t_k of the sensor frame they were computed from.
std_msgs/Header header

bool active                # the robot moves or turns (with hysteresis)
bool food                  # the right light sensor sees a food light (with hysteresis)
bool home                  # the ceiling light sensor sees the lit home spot (with hysteresis)
bool distraction           # a sensor pattern new against a short memory (eq. 4, with hysteresis)

float64 active_level       # dimensionless, >= 0: the motion as a fraction of the nominal speed or turn rate
float64 food_level         # lux: the right light reading (NaN for a non-finite reading)
float64 home_level         # lux: the ceiling light reading (NaN for a non-finite reading)
float64 distraction_level  # dimensionless, >= 0: the novelty of the sensor pattern in units of the habituated threshold
