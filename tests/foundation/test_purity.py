"""Pure cores, thin nodes: no core imports rclpy or the graph's messages (emobot_interfaces).

A node module is `node.py`, `*_node.py`, or anything under `emobot_common/ros/`;
everything else in src/ is core (or a plain tool) and must run without ROS.
The check reads the import statements of every module, so a core that reaches
rclpy indirectly through an emobot_common.ros helper is caught too.
"""
import ast
import os
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SRC = os.path.join(ROOT, 'src')


def python_modules():
    for package in sorted(os.listdir(SRC)):
        base = os.path.join(SRC, package, package)
        for folder, _dirs, files in os.walk(base):
            for name in sorted(files):
                if name.endswith('.py'):
                    yield os.path.relpath(os.path.join(folder, name), SRC)


def is_node_module(path: str) -> bool:
    name = os.path.basename(path)
    return (name == 'node.py' or name.endswith('_node.py')
            or f'emobot_common{os.sep}ros{os.sep}' in path)


def imported_modules(path: str):
    with open(os.path.join(SRC, path)) as stream:
        tree = ast.parse(stream.read(), filename=path)
    for item in ast.walk(tree):
        if isinstance(item, ast.Import):
            for alias in item.names:
                yield alias.name
        elif isinstance(item, ast.ImportFrom) and item.module and item.level == 0:
            yield item.module


CORES = [path for path in python_modules() if not is_node_module(path)]


def test_there_are_cores_and_nodes():
    assert len(CORES) > 10
    assert any(is_node_module(path) for path in python_modules())


@pytest.mark.parametrize('path', CORES)
def test_core_module_does_not_import_rclpy(path):
    forbidden = [name for name in imported_modules(path)
                 if name.split('.')[0] in ('rclpy', 'emobot_interfaces')
                 or name.startswith('emobot_common.ros')]
    assert not forbidden, f'{path} is a core module but imports {forbidden}'


def test_the_check_detects_an_rclpy_import(tmp_path, monkeypatch):
    fake = tmp_path / 'emobot_fake' / 'emobot_fake'
    fake.mkdir(parents=True)
    (fake / 'core.py').write_text('import numpy\nfrom rclpy.node import Node\n')
    monkeypatch.setattr(sys.modules[__name__], 'SRC', str(tmp_path))
    assert ('rclpy.node'
            in list(imported_modules(os.path.join('emobot_fake', 'emobot_fake', 'core.py'))))
