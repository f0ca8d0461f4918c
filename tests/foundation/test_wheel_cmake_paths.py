"""scripts/wheel_cmake_paths.py points the wheels' CMake exports at this Python and numpy."""
import os
import runpy
import sys
import sysconfig

import numpy
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, 'scripts', 'wheel_cmake_paths.py')
tool = runpy.run_path(SCRIPT)

BUILT_ON = ('/opt/python/cp311-cp311/include/python3.11;'
            '/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include')
EXPORT = f'''set_target_properties(std_msgs::std_msgs__rosidl_generator_py PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES "{BUILT_ON}"
  INTERFACE_LINK_LIBRARIES "std_msgs::std_msgs__rosidl_generator_c"
)
'''


def prefix_with(tmp_path, text):
    cmake = tmp_path / 'share' / 'std_msgs' / 'cmake'
    cmake.mkdir(parents=True)
    path = cmake / 'export_std_msgs__rosidl_generator_pyExport.cmake'
    path.write_text(text)
    return path


def test_the_build_machines_paths_become_this_interpreters_and_a_second_run_changes_nothing(
        tmp_path):
    path = prefix_with(tmp_path, EXPORT)
    assert tool['main']([str(tmp_path)]) == 0
    text = path.read_text()
    wanted = f'"{sysconfig.get_paths()["include"]};{numpy.get_include()}"'
    assert wanted in text and '/opt/python' not in text
    # the rest unchanged
    assert 'INTERFACE_LINK_LIBRARIES "std_msgs::std_msgs__rosidl_generator_c"' in text
    mtime = path.stat().st_mtime_ns
    assert tool['main']([str(tmp_path)]) == 0
    assert path.read_text() == text and path.stat().st_mtime_ns == mtime


def test_the_installed_wheels_name_existing_directories():
    """What the set-up did to .venv: every Python or numpy include directory named exists."""
    prefix = sys.prefix
    if not os.path.isdir(os.path.join(prefix, 'share', 'std_msgs', 'cmake')):
        pytest.skip('no ROS wheels in this interpreter (a system ROS 2)')
    assert tool['main']([prefix]) == 0


def test_a_python_without_headers_is_named(tmp_path, monkeypatch):
    prefix_with(tmp_path, EXPORT)
    monkeypatch.setitem(
        tool['main'].__globals__, 'sysconfig',
        type('S', (), {'get_paths': staticmethod(lambda: {'include': str(tmp_path / 'none')})}))
    with pytest.raises(SystemExit) as stop:
        tool['main']([str(tmp_path)])
    assert 'Python.h not found' in str(stop.value) and 'python3.' in str(stop.value)


def test_usage():
    with pytest.raises(SystemExit, match='usage'):
        tool['main']([])
