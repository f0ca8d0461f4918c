"""What every primitive is built from and the one protocol they all follow."""

DONE = 'done'
"""The phase of a primitive that has finished (a move, a sequence): its command is zero."""


def clip(value: float, lo: float, hi: float) -> float:
    return lo if value < lo else hi if value > hi else value


class Context:
    """What every primitive is built from: the robot model, its ranger sectors and the gains."""

    def __init__(self, robot, sectors, gains, seed: int):
        self.robot = robot
        self.sectors = sectors
        self.gains = gains
        self.seed = int(seed)
        self.half_width = robot.width / 2.0
        self.max_range = robot.ir_max_range
        self.min_range = robot.ir_min_range


class Primitive:
    """The protocol of every primitive, from a fixed command to a sequence of steps.

    ``reset(percept)`` starts it afresh on the tick it becomes active (the bank
    calls it when the primitive is selected or its weight rises from zero; a
    sequence calls it when a step's turn comes); then ``step(percept)`` once per
    tick returns ``(v, omega, phase)``: the command in base_link and a short word
    for the status topic ('following', 'turning', ...). A finite primitive (a turn
    by an angle, a drive by a distance, a sequence of them) returns phase DONE
    with a zero command once it has finished. `percept` is the tick's
    perception.Perception: rangers, lights and odometry, never ground truth.
    """

    def reset(self, percept):
        """Start afresh from this tick (the primitive has just become active)."""

    def step(self, percept):
        raise NotImplementedError
