"""ROS 2 launch files for a system ROS 2, made from the graph `scripts/emobot run` starts.

Each launch file is XML (the `ros2 launch` front end needs no Python here) with
one <node> per NodeSpec of emobot_bringup.graph.build_graph, the same package,
executable, name and parameters, in the same order, and the arguments `seed`
and `world` in place of those parameters:

    ros2 launch emobot_bringup emobot.launch.xml seed:=3 world:=open_room
    ros2 launch emobot_bringup emobot_lockstep.launch.xml      # as --speed max

What the runner adds around the nodes (a leased domain, the lifeline, run.json,
the ordered SIGINT) is not in them: `ros2 launch` stops the nodes itself. The
files in src/emobot_bringup/launch are written by

    python3 -m emobot_bringup.launch_file src/emobot_bringup/launch

and a test fails when they differ from what this module makes of the graph.
"""
import os
import sys
from xml.sax.saxutils import quoteattr

from emobot_bringup.graph import RunOptions, build_graph

ARGUMENTS = (
    ('seed', 'seed', 'seed of every random generator of the graph'),
    ('world', 'world', "simulator world: a name ('default', 'open_room') or a YAML path"),
)
"""(launch argument, node parameter it stands for, description)."""

FILES = {
    'emobot.launch.xml': ('the EMOBOT graph on the simulated robot at real time, recorded',
                          RunOptions()),
    'emobot_lockstep.launch.xml': (
        'the EMOBOT graph in lockstep with the simulator (speed max), recorded',
        RunOptions(speed='max')),
}


def _text(value) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    return str(value)


def launch_xml(title: str, options: RunOptions) -> str:
    if '--' in title:
        raise ValueError(f'an XML comment cannot hold "--": {title!r}')
    defaults = {parameter: _text(getattr(options, parameter)) for _, parameter, _ in ARGUMENTS}
    lines = ['<?xml version="1.0"?>',
             f'<!-- {title}. Made by emobot_bringup.launch_file from emobot_bringup.graph; '
             'do not edit. -->',
             '<launch>']
    for argument, parameter, description in ARGUMENTS:
        lines.append(f'  <arg name="{argument}" default={quoteattr(defaults[parameter])} '
                     f'description={quoteattr(description)}/>')
    for spec in build_graph(options):
        node = (f'  <node pkg="{spec.package}" exec="{spec.executable}" name="{spec.name}" '
                'output="screen"')
        params = []
        for key, value in spec.params.items():
            if value is None:
                continue
            argument = next((a for a, p, _ in ARGUMENTS if p == key), None)
            text = f'$(var {argument})' if argument else _text(value)
            params.append(f'    <param name="{key}" value={quoteattr(text)}/>')
        lines += [node + '>'] + params + ['  </node>'] if params else [node + '/>']
    lines.append('</launch>')
    return '\n'.join(lines) + '\n'


def launch_files() -> dict:
    """{file name: XML text} of every launch file of emobot_bringup."""
    return {name: launch_xml(title, options) for name, (title, options) in FILES.items()}


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print('usage: python3 -m emobot_bringup.launch_file DIRECTORY', file=sys.stderr)
        return 2
    os.makedirs(argv[0], exist_ok=True)
    for name, text in launch_files().items():
        with open(os.path.join(argv[0], name), 'w', encoding='utf-8') as stream:
            stream.write(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
