"""The description of one node parameter, as plain data.

Kept free of ROS so that a core's parameter table can be shared by its node
(which declares it, emobot_common.ros.params) and by its command-line tools.
"""
from dataclasses import dataclass
from typing import Any, Optional, Sequence


@dataclass(frozen=True)
class ParamSpec:
    name: str
    default: Any
    description: str
    min: Optional[float] = None
    max: Optional[float] = None
    choices: Optional[Sequence[str]] = None
    read_only: bool = False
