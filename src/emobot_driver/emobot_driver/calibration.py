"""Raw board values -> SI units: infrared ADC counts -> metres, light counts -> lux.

The infrared curve is a table of (distance, volts) points of a Sharp-style
ranger (calibration.yaml beside this module; its source is given there).
The output voltage of these sensors is close to linear in 1/distance, so the
table is interpolated linearly in 1/distance, which needs far fewer points than
interpolating in distance for the same accuracy.

Readings follow REP 117 (sensor_msgs/Range): +inf when nothing is within
max_range, -inf when the object is closer than min_range, nan when the value
is invalid (the board's fault marker, or a count the ADC cannot produce).
"""
from dataclasses import dataclass
import math
import os

import numpy as np

from emobot_common.files import read_yaml

from emobot_driver.protocol import IR_FAULT


def default_calibration_path() -> str:
    return os.path.join(os.path.dirname(__file__), 'calibration.yaml')


@dataclass(frozen=True)
class LightGain:
    gain: float
    offset: float

    def lux(self, raw: int) -> float:
        return self.gain * raw + self.offset


@dataclass(frozen=True)
class Calibration:
    adc_max: int                 # largest count the ADC can produce
    adc_vref: float
    distances: np.ndarray        # metres, increasing
    volts: np.ndarray            # decreasing
    min_range: float
    max_range: float
    light_right: LightGain
    light_ceiling: LightGain
    counts_per_metre: float
    track_width_factor: float

    def ir_ranges(self, raw) -> np.ndarray:
        """Metres per sensor (REP 117 infinities, nan for invalid) from raw ADC counts."""
        raw = np.asarray(raw, dtype=float)
        volts = raw * (self.adc_vref / self.adc_max)
        # np.interp needs increasing x: the curve reversed runs in increasing volts.
        inv = np.interp(volts, self.volts[::-1], 1.0 / self.distances[::-1])
        metres = 1.0 / inv
        out = np.where(metres < self.min_range, -math.inf,
                       np.where(metres > self.max_range, math.inf, metres))
        # Outside the table the curve says nothing: beyond its far end nothing is seen,
        # above its near end the object is too close.
        out = np.where(volts < self.volts[-1], math.inf, out)
        out = np.where(volts > self.volts[0], -math.inf, out)
        invalid = (raw == IR_FAULT) | (raw > self.adc_max) | (raw < 0)
        return np.where(invalid, math.nan, out)


def _number(doc, key, where, positive=True) -> float:
    try:
        value = float(doc[key])
    except KeyError:
        raise ValueError(f'{where}.{key}: missing') from None
    except (TypeError, ValueError):
        raise ValueError(f'{where}.{key}: expected a number, got {doc[key]!r}') from None
    if not math.isfinite(value) or (positive and value <= 0.0):
        raise ValueError(f'{where}.{key}: expected a {"positive " if positive else ""}finite '
                         f'number, got {value}')
    return value


def _section(doc, key, where=''):
    value = doc.get(key) if isinstance(doc, dict) else None
    if not isinstance(value, (dict, list)):
        raise ValueError(f'{where}{key}: missing or not a mapping')
    return value


def load_calibration(path: str = None, min_range: float = 0.10,
                     max_range: float = 0.80) -> Calibration:
    """Load and check a calibration file; every error names the file and the field.

    The infrared curve must cover [min_range, max_range] (the robot's reliable
    range, robot.yaml), with distance increasing and voltage decreasing.
    """
    path = path or default_calibration_path()
    try:
        doc = read_yaml(path, 'calibration')
        ir = _section(doc, 'infrared')
        adc_bits = int(_number(ir, 'adc_bits', 'infrared'))
        if not 1 <= adc_bits <= 15:
            raise ValueError(f'infrared.adc_bits: expected 1-15, got {adc_bits}')
        curve = _section(ir, 'curve', 'infrared.')
        if not isinstance(curve, list) or len(curve) < 2:
            raise ValueError(
                'infrared.curve: expected a list of at least 2 {distance, volts} points')
        points = []
        for i, point in enumerate(curve):
            if not isinstance(point, dict):
                raise ValueError(
                    f'infrared.curve[{i}]: expected {{distance, volts}}, got {point!r}')
            points.append((_number(point, 'distance', f'infrared.curve[{i}]'),
                           _number(point, 'volts', f'infrared.curve[{i}]')))
        distances = np.array([p[0] for p in points])
        volts = np.array([p[1] for p in points])
        if np.any(np.diff(distances) <= 0) or np.any(np.diff(volts) >= 0):
            raise ValueError(
                'infrared.curve: distance must strictly increase and volts strictly decrease')
        if distances[0] > min_range + 1e-9 or distances[-1] < max_range - 1e-9:
            raise ValueError(f'infrared.curve: covers {distances[0]}-{distances[-1]} m, '
                             f'must cover the reliable range {min_range}-{max_range} m')
        light = _section(doc, 'light')
        gains = {}
        for which in ('right', 'ceiling'):
            entry = _section(light, which, 'light.')
            gains[which] = LightGain(_number(entry, 'gain', f'light.{which}'),
                                     _number(entry, 'offset', f'light.{which}', positive=False))
        enc = _section(doc, 'encoders')
        return Calibration(
            adc_max=2 ** adc_bits - 1, adc_vref=_number(ir, 'adc_vref', 'infrared'),
            distances=distances, volts=volts, min_range=min_range, max_range=max_range,
            light_right=gains['right'], light_ceiling=gains['ceiling'],
            counts_per_metre=_number(enc, 'counts_per_metre', 'encoders'),
            track_width_factor=_number(enc, 'track_width_factor', 'encoders'))
    except ValueError as exc:
        text = str(exc)
        raise ValueError(text if text.startswith(f'{path}: ') else f'{path}: {text}') from None
