"""The robot description (robot.yaml, or another description by name) as plain data.

The simulator, the hardware driver and the behaviour primitives all read the same
file, so that "sensor 4 looks left" means the same thing everywhere. The shipped
descriptions are named in contract.ROBOTS: `emobot` (robot.yaml, 18 rangers) and
`five_sensor` (robot_five_sensor.yaml, the five rangers of paper §6.2, Fig. 7).
"""
from dataclasses import dataclass
import math
import os

from emobot_common.contract import NUM_IR, ROBOTS
from emobot_common.files import read_yaml
from emobot_common.param_spec import ParamSpec


@dataclass(frozen=True)
class RangerPose:
    x: float
    y: float
    heading: float  # rad, in base_link


@dataclass(frozen=True)
class RobotModel:
    length: float
    width: float
    height: float
    mass: float
    track_width: float
    max_speed: float
    max_turn_rate: float      # rad/s
    max_track_speed: float
    max_track_accel: float
    ir_min_range: float
    ir_max_range: float
    ir_beam_width: float
    ir_rays_per_beam: int
    ir_noise_std: float
    ir: tuple                 # NUM_IR RangerPose
    light_right: RangerPose
    light_ceiling: RangerPose

    def sensors_facing(self, lo_deg: float, hi_deg: float) -> tuple:
        """Indices of the rangers whose heading lies in [lo_deg, hi_deg]."""
        out = []
        for i, pose in enumerate(self.ir):
            heading = math.degrees(pose.heading)
            if lo_deg <= heading <= hi_deg:
                out.append(i)
        return tuple(out)


ROBOT_PARAM = ParamSpec('robot', ROBOTS[0], 'robot description: a shipped name '
                        f'({", ".join(ROBOTS)}) or a path to a YAML file', read_only=True)
"""The `robot` parameter of the nodes that need the robot's body and rangers (sim, behaviours)."""


def default_robot_path() -> str:
    return os.path.join(os.path.dirname(__file__), 'robot.yaml')


_FILES = {'emobot': 'robot.yaml', 'five_sensor': 'robot_five_sensor.yaml'}
assert tuple(_FILES) == ROBOTS


def robot_path(name_or_path: str = None) -> str:
    """The file of a shipped robot description by name (contract.ROBOTS), or a path as given;
    None or '' is the EMOBOT robot."""
    if not name_or_path:
        return default_robot_path()
    if name_or_path in _FILES:
        return os.path.join(os.path.dirname(__file__), _FILES[name_or_path])
    if name_or_path.endswith(('.yaml', '.yml')) or os.sep in name_or_path:
        return name_or_path
    raise ValueError(
        f'robot {name_or_path!r}: not a shipped robot (one of {list(ROBOTS)}) nor a .yaml path')


def _pose(entry, where):
    try:
        return RangerPose(float(entry['x']), float(entry['y']),
                          math.radians(float(entry.get('heading', 0.0))))
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f'{where}: expected x, y and heading numbers ({exc})') from None


def load_robot(path: str = None) -> RobotModel:
    """Load and validate a robot description (a name of contract.ROBOTS or a path; None: the
    EMOBOT robot); errors name the file and the field."""
    path = robot_path(path)
    doc = read_yaml(path, 'robot description')
    try:
        body, drive, ir, light = doc['body'], doc['drive'], doc['infrared'], doc['light']
        sensors = ir['sensors']
        if not 1 <= len(sensors) <= NUM_IR:
            raise ValueError(
                f'infrared.sensors: expected 1 to {NUM_IR} sensors, found {len(sensors)}')
        return RobotModel(
            length=float(body['length']), width=float(body['width']), height=float(body['height']),
            mass=float(body['mass']), track_width=float(drive['track_width']),
            max_speed=float(drive['max_speed']),
            max_turn_rate=math.radians(float(drive['max_turn_rate'])),
            max_track_speed=float(drive['max_track_speed']),
            max_track_accel=float(drive['max_track_accel']),
            ir_min_range=float(ir['min_range']), ir_max_range=float(ir['max_range']),
            ir_beam_width=float(ir['beam_width']), ir_rays_per_beam=int(ir['rays_per_beam']),
            ir_noise_std=float(ir['noise_std']),
            ir=tuple(_pose(s, f'infrared.sensors[{i}]') for i, s in enumerate(sensors)),
            light_right=_pose(light['right'], 'light.right'),
            light_ceiling=_pose(light['ceiling'], 'light.ceiling'),
        )
    except KeyError as exc:
        raise ValueError(f'{path}: missing field {exc}') from None
    except (ValueError, TypeError) as exc:
        raise ValueError(f'{path}: {exc}') from None
