# The internal value system after one tick (topic ivs/state): drives and emotions,
# paper sections 4.2-4.3. Each value is also on ivs/<name> (std_msgs/Float32) for plotting tools.

# stamp: t_k of the virtual sensors it was integrated up to.
std_msgs/Header header

# Which value set of the IVS produced the values: "emobot" (the paper's four drives and four
# emotions) or "sim62" (the five values of the paper's section 6.2 simulation).
string value_set

# The value set's names, in its order; for "emobot": fatigue, hunger, homesickness, curiosity
# (the drives, eq. 1-4), then fear, anger, boredom, happiness (the emotions, eq. 5-8).
string[] names

# Dimensionless, each in [-1, 1]; one per name.
float64[] values
