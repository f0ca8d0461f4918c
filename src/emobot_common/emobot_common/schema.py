"""One schema per configurable thing: a dataclass whose fields describe their own parameters.

A core's configuration is a dataclass; each field is made with `setting` (one
parameter), `setting_map` (a dict field, one parameter per key) or `settings_of`
(a nested configuration whose parameters join its owner's, flat). Everything else
comes from the class, so nothing is written twice:

- `param_specs(Config)`: the ParamSpecs the node declares (emobot_common.ros.params);
- `from_params(Config, values)`: an instance from a flat {parameter name: value}
  mapping, as a node reads it at start-up (string arrays arrive as lists, or as
  None for `name:=[]`);
- `check(instance)`: every field against its range and choices, with a message that
  names the parameter (a class adds its cross-field rules after calling it);
- `resolve(specs, overrides)`: the same check for a core configured by a flat table of
  ParamSpecs (the IVS, the virtual sensors, the behaviour gains);
- `markdown_table(specs)`: the parameter table of the docs.

    @dataclass
    class Config:
        rate: float = setting(20.0, 'ticks per second', min=1.0, max=100.0)
        modes: tuple = setting(('a',), 'modes to run')
"""
from dataclasses import MISSING, dataclass, field, fields
import math
from typing import Any, Iterator, Optional, Sequence

from emobot_common.param_spec import ParamSpec

_KEY = 'emobot.setting'


@dataclass(frozen=True)
class _Setting:
    description: str
    min: Optional[float] = None
    max: Optional[float] = None
    choices: Optional[Sequence[str]] = None
    read_only: bool = True
    name: Optional[str] = None          # the parameter's name when it is not the field's
    keys: Optional[Sequence[str]] = None
    nested: Optional[type] = None


def setting(default, description: str, *, min=None, max=None, choices=None, read_only=True,
            name=None):
    """A field that is one parameter. A tuple default is a string-array parameter."""
    meta = {_KEY: _Setting(description, min, max, choices, read_only, name)}
    return field(default=default, metadata=meta)


def setting_map(defaults: dict, description: str, *, name: str, min=None, max=None,
                read_only=True):
    """A dict field with one parameter per key: `name` and `description` hold `{key}`."""
    meta = {_KEY: _Setting(description, min, max, None, read_only, name, keys=tuple(defaults))}
    return field(default_factory=lambda: dict(defaults), metadata=meta)


def settings_of(config_class: type):
    """A nested configuration: its parameters are declared beside its owner's."""
    return field(default_factory=config_class, metadata={_KEY: _Setting('', nested=config_class)})


def _settings(config_class) -> Iterator:
    for f in fields(config_class):
        s = f.metadata.get(_KEY)
        if s is None:
            raise TypeError(f'{config_class.__name__}.{f.name} is not described by setting()')
        yield f, s


def _field_default(f):
    return f.default_factory() if f.default is MISSING else f.default


def _flat(config) -> Iterator:
    """(ParamSpec, value) of every parameter of a configuration instance, nested ones included."""
    for f, s in _settings(type(config)):
        value = getattr(config, f.name)
        if s.nested is not None:
            yield from _flat(value)
        elif s.keys is not None:
            unknown = [key for key in value if key not in s.keys]
            if unknown:
                raise ValueError(f'{s.name.format(key=unknown[0])}: {unknown[0]!r} is not one of '
                                 f'{list(s.keys)}')
            defaults = _field_default(f)
            for key in s.keys:
                yield (ParamSpec(s.name.format(key=key), defaults[key],
                                 s.description.format(key=key), s.min, s.max, None,
                                 s.read_only), value.get(key, defaults[key]))
        else:
            default = _field_default(f)
            yield (ParamSpec(s.name or f.name,
                             list(default) if isinstance(default, tuple) else default,
                             s.description, s.min, s.max, s.choices, s.read_only), value)


def param_specs(config_class) -> list:
    """The ParamSpecs of every parameter of the class, nested ones included, in field order."""
    return [spec for spec, _ in _flat(config_class())]


def from_params(config_class, values: dict):
    """An instance from {parameter name: value}; parameters not given keep their defaults."""
    kwargs = {}
    for f, s in _settings(config_class):
        if s.nested is not None:
            kwargs[f.name] = from_params(s.nested, values)
        elif s.keys is not None:
            given = _field_default(f)
            given.update({key: values[s.name.format(key=key)] for key in s.keys
                          if s.name.format(key=key) in values})
            kwargs[f.name] = given
        elif (s.name or f.name) in values:
            value = values[s.name or f.name]
            if isinstance(f.default, tuple):
                value = tuple(value or ())
            kwargs[f.name] = value
    return config_class(**kwargs)


def check_value(spec: ParamSpec, value, kind: str = 'parameter'):
    """`value` as the parameter's type if `spec` allows it, else ValueError naming the parameter.

    The one check of a parameter's value, for a dataclass schema (`check`) and for a
    table of ParamSpecs (`resolve`): numbers finite and in [min, max], strings among the
    choices, booleans and string arrays as they are.
    """
    default, where = spec.default, f'{kind} {spec.name!r} = {value!r}'
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError(f'{where}: must be true or false')
        return value
    if isinstance(default, (int, float)):
        if (isinstance(value, bool) or not isinstance(value, (int, float))
                or not math.isfinite(value)):
            raise ValueError(f'{where}: must be a finite number')
        if ((spec.min is not None and value < spec.min)
                or (spec.max is not None and value > spec.max)):
            low = '-inf' if spec.min is None else f'{spec.min:g}'
            high = 'inf' if spec.max is None else f'{spec.max:g}'
            raise ValueError(f'{where}: outside [{low}, {high}]')
        return float(value) if isinstance(default, float) else value
    if isinstance(default, str) and (not isinstance(value, str)
                                     or (spec.choices and value not in spec.choices)):
        raise ValueError(f'{where}: must be one of {list(spec.choices or ())}')
    return value


def check(config) -> None:
    """Raise ValueError naming the first parameter outside its range or choices
    (nested ones too)."""
    for spec, value in _flat(config):
        check_value(spec, value)


def resolve(specs: Sequence[ParamSpec], overrides: Optional[dict] = None,
            kind: str = 'parameter') -> dict:
    """{name: value} of a table of ParamSpecs: the defaults with `overrides` applied
    (text becomes a number where the parameter is one), every value checked; an unknown name
    lists the known ones."""
    by_name = {spec.name: spec for spec in specs}
    values = {spec.name: spec.default for spec in specs}
    for name, value in (overrides or {}).items():
        spec = by_name.get(name)
        if spec is None:
            raise ValueError(f'unknown {kind} {name!r} (known: {", ".join(sorted(by_name))})')
        numeric = isinstance(spec.default, (int, float)) and not isinstance(spec.default, bool)
        if isinstance(value, str) and numeric:
            try:
                value = float(value)
            except ValueError:
                raise ValueError(f'{kind} {name!r} = {value!r}: not a number') from None
        values[name] = value
    return {name: check_value(by_name[name], value, kind) for name, value in values.items()}


def _type_name(value: Any) -> str:
    if isinstance(value, bool):
        return 'bool'
    if isinstance(value, int):
        return 'int'
    if isinstance(value, float):
        return 'double'
    if isinstance(value, (list, tuple)):
        return 'string[]'
    return 'string'


def _shown(value: Any) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, (list, tuple)):
        return '[' + ', '.join(map(str, value)) + ']'
    if isinstance(value, float):
        return f'{value:g}'
    return '""' if value == '' else str(value)


def _number(value) -> str:
    return str(int(value)) if float(value).is_integer() and abs(value) < 1e15 else f'{value:g}'


def _range(spec: ParamSpec) -> str:
    if spec.choices:
        return ', '.join(spec.choices)
    if spec.min is not None and spec.max is not None:
        return f'{_number(spec.min)} – {_number(spec.max)}'
    if spec.min is not None:
        return f'≥ {_number(spec.min)}'
    if spec.max is not None:
        return f'≤ {_number(spec.max)}'
    return ''


def markdown_table(specs: Sequence[ParamSpec]) -> str:
    """The docs' parameter table: one row per parameter, as the node declares it."""
    rows = ['| parameter | type | default | range | meaning |', '|---|---|---|---|---|']
    rows += [f'| {s.name} | {_type_name(s.default)} | {_shown(s.default)} | {_range(s)} | '
             f'{s.description.replace("|", "/")} |' for s in specs]
    return '\n'.join(rows) + '\n'
