# The robot's collisions with the walls (topic contacts), from the simulator.

# stamp: t_k of the tick.
std_msgs/Header header

uint32 count               # contacts since the start of the run (cumulative; a new contact adds one)
bool in_contact            # touching a wall now
