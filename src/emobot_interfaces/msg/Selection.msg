# The action selection's decision for one tick (topic selection), paper section 5.4, and why.

# stamp: t_k of the internal values it answers.
std_msgs/Header header

# The canonical ids of the behaviours chosen from, in the selector's order.
string[] behaviours

# Dimensionless, >= 0, one per behaviour, summing to 1: one-hot when switching (paper 5.2).
float64[] weights

# The selected behaviour (the one of the largest weight).
string behaviour

# The box of the action-selection matrix: the internal values spanning it (outermost first)
# and the quantised level of each, 0..3 for vL, L, H, vH (LEVEL_* below).
string[] axes
uint8[] levels
uint8 LEVEL_VERY_LOW = 0
uint8 LEVEL_LOW = 1
uint8 LEVEL_HIGH = 2
uint8 LEVEL_VERY_HIGH = 3

# Dimensionless, one per behaviour: the priorities of the box (policy matrix), or the
# network's outputs mapped to [0, 1] (policy neural).
float64[] priorities
