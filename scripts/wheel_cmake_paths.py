"""Point the CMake files of the ROS 2 wheels at this Python and this numpy.

The ros-jazzy-* wheels were built on another machine, and the CMake files their
message packages export for the Python type support (share/<pkg>/cmake/
export_<pkg>__rosidl_generator_pyExport.cmake and its siblings) name that
machine's Python and numpy include directories (/opt/python/cp311-cp311/...).
CMake refuses a target whose INTERFACE_INCLUDE_DIRECTORIES do not exist, so a
message package that depends on them (emobot_interfaces on std_msgs) cannot be
built until those paths are the ones of the interpreter running this script.

Every absolute include directory of a Python (…/include/pythonX.Y) or of numpy
(…/numpy/_core/include, …/numpy/core/include) in an INTERFACE_INCLUDE_DIRECTORIES
line of share/*/cmake/*.cmake under PREFIX is replaced by this interpreter's.
Running it again changes nothing. Exit code 0 when every file is right, 1 with
a line naming what is missing otherwise.

    python scripts/wheel_cmake_paths.py PREFIX
"""
import glob
import os
import re
import sys
import sysconfig

_LINE = re.compile(r'^(\s*INTERFACE_INCLUDE_DIRECTORIES\s+")([^"]*)(".*)$', re.M)
_PYTHON_INCLUDE = re.compile(r'/include/python3\.[0-9]+[a-z]*$')
_NUMPY_INCLUDE = re.compile(r'/numpy/(?:_core|core)/include$')


def wanted_paths():
    """(python include, numpy include) of this interpreter; SystemExit naming what is missing."""
    python_include = sysconfig.get_paths()['include']
    if not os.path.isfile(os.path.join(python_include, 'Python.h')):
        sys.exit(f'wheel_cmake_paths: {python_include}/Python.h not found: '
                 f'this Python ({sys.executable}) has no development headers, '
                 'which building a message package needs (Debian/Ubuntu: '
                 f'apt-get install python{sys.version_info[0]}.{sys.version_info[1]}-dev)')
    try:
        import numpy
    except ImportError:
        sys.exit(f'wheel_cmake_paths: numpy is not installed for {sys.executable} '
                 '(requirements.txt pins it)')
    numpy_include = numpy.get_include()
    if not os.path.isdir(numpy_include):
        sys.exit(f'wheel_cmake_paths: numpy include directory {numpy_include} not found')
    return python_include, numpy_include


def rewrite(text: str, python_include: str, numpy_include: str) -> str:
    def fix_line(match):
        paths = []
        for path in match.group(2).split(';'):
            if _PYTHON_INCLUDE.search(path):
                path = python_include
            elif _NUMPY_INCLUDE.search(path):
                path = numpy_include
            paths.append(path)
        return match.group(1) + ';'.join(paths) + match.group(3)
    return _LINE.sub(fix_line, text)


def main(argv):
    if len(argv) != 1:
        sys.exit('usage: wheel_cmake_paths.py PREFIX')
    prefix = argv[0]
    python_include, numpy_include = wanted_paths()
    changed = 0
    for path in sorted(glob.glob(os.path.join(prefix, 'share', '*', 'cmake', '*.cmake'))):
        with open(path, encoding='utf-8') as stream:
            text = stream.read()
        new = rewrite(text, python_include, numpy_include)
        if new == text:
            continue
        temporary = path + '.emobot-tmp'
        with open(temporary, 'w', encoding='utf-8') as stream:
            stream.write(new)
        os.replace(temporary, path)
        changed += 1
    # Check what CMake will check: every include directory these files name must exist.
    for path in sorted(glob.glob(os.path.join(prefix, 'share', '*', 'cmake', '*.cmake'))):
        with open(path, encoding='utf-8') as stream:
            for match in _LINE.finditer(stream.read()):
                for directory in match.group(2).split(';'):
                    if (_PYTHON_INCLUDE.search(directory) or _NUMPY_INCLUDE.search(directory)) \
                            and not os.path.isdir(directory):
                        sys.exit(f'wheel_cmake_paths: {path} still names {directory}, '
                                 'which does not exist')
    if changed:
        print(f'wheel_cmake_paths: {changed} CMake files now name {python_include} '
              f'and {numpy_include}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
