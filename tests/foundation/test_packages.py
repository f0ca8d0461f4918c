"""Every package is a real ROS 2 package: the Python ones ament_python packages that `ros2 run` can
use, emobot_interfaces an ament_cmake message package; and the packages are layered: none imports
one of its own layer or above (LAYERS)."""
import ast
import configparser
import os
import re
import xml.etree.ElementTree as ET

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SRC = os.path.join(ROOT, 'src')
ALL_PACKAGES = sorted(p for p in os.listdir(SRC)
                      if os.path.isfile(os.path.join(SRC, p, 'package.xml')))
INTERFACES = 'emobot_interfaces'
PACKAGES = [p for p in ALL_PACKAGES if p != INTERFACES]
"""The ament_python packages."""
LAYERS = (
    {INTERFACES},
    {'emobot_common'},
    {'emobot_sim', 'emobot_driver', 'emobot_sensors', 'emobot_ivs', 'emobot_selector',
     'emobot_behaviours', 'emobot_bag'},
    {'emobot_bringup'},
    {'emobot_experiments'},
)
"""Lowest first: a package may import only packages of the layers below its own."""
REQUIRED = {'emobot_sim', 'emobot_sensors', 'emobot_ivs', 'emobot_selector', 'emobot_behaviours'}
# Python modules that come from ROS packages: importing one needs an exec_depend on the package.
ROS_MODULE_PACKAGES = ('rclpy', 'std_msgs', 'sensor_msgs', 'nav_msgs', 'geometry_msgs',
                       'visualization_msgs', 'rosgraph_msgs', 'diagnostic_msgs', 'std_srvs',
                       'rcl_interfaces', 'builtin_interfaces', INTERFACES)


def exec_depends(package):
    root = ET.parse(os.path.join(SRC, package, 'package.xml')).getroot()
    return root, ({e.text for e in root.findall('exec_depend')}
                  | {e.text for e in root.findall('depend')})


def imported_ros_packages(package):
    found = set()
    for folder, _dirs, files in os.walk(os.path.join(SRC, package, package)):
        for name in files:
            if not name.endswith('.py'):
                continue
            with open(os.path.join(folder, name)) as stream:
                tree = ast.parse(stream.read())
            for item in ast.walk(tree):
                names = [a.name for a in item.names] if isinstance(
                    item, ast.Import) else ([item.module] if isinstance(item, ast.ImportFrom)
                                            and item.module and item.level == 0 else [])
                for module in names:
                    top = module.split('.')[0]
                    if top in ROS_MODULE_PACKAGES or (top.startswith('emobot_')
                                                      and top != package):
                        found.add(top)
    return found


def test_the_required_packages_exist():
    assert REQUIRED <= set(PACKAGES) and INTERFACES in ALL_PACKAGES


def layer_of(package):
    return next(i for i, layer in enumerate(LAYERS) if package in layer)


def test_every_package_has_a_layer():
    assert set().union(*LAYERS) == set(ALL_PACKAGES)


@pytest.mark.parametrize('package', PACKAGES)
def test_no_package_imports_one_of_its_layer_or_above(package):
    upward = sorted(p for p in imported_ros_packages(package)
                    if p.startswith('emobot_') and layer_of(p) >= layer_of(package))
    assert not upward, (f'{package} (layer {layer_of(package)}) imports {upward}, '
                        'of its own layer or above')


def test_the_layer_check_sees_an_upward_import(tmp_path, monkeypatch):
    fake = tmp_path / 'emobot_common' / 'emobot_common'
    fake.mkdir(parents=True)
    (fake / 'core.py').write_text('from emobot_selector.selector import Selector\n')
    monkeypatch.setitem(globals(), 'SRC', str(tmp_path))
    assert 'emobot_selector' in imported_ros_packages('emobot_common')


def test_the_interface_package_is_an_ament_cmake_message_package():
    root = ET.parse(os.path.join(SRC, INTERFACES, 'package.xml')).getroot()
    assert root.get('format') == '3' and root.findtext('name') == INTERFACES
    assert root.find('export').findtext('build_type') == 'ament_cmake'
    assert root.findtext('member_of_group') == 'rosidl_interface_packages'
    with open(os.path.join(SRC, INTERFACES, 'CMakeLists.txt')) as stream:
        listed = set(re.findall(r'"(msg/[A-Za-z]+\.msg)"', stream.read()))
    shipped = {f'msg/{name}' for name in os.listdir(os.path.join(SRC, INTERFACES, 'msg'))}
    assert listed == shipped and len(shipped) == 5


@pytest.mark.parametrize('name', sorted(os.listdir(os.path.join(SRC, INTERFACES, 'msg'))))
def test_every_field_of_the_messages_is_explained(name):
    """A comment on or above the field's line: its unit, frame or meaning (docs/interfaces.md)."""
    with open(os.path.join(SRC, INTERFACES, 'msg', name)) as stream:
        lines = stream.read().splitlines()
    for i, line in enumerate(lines):
        if line.strip() and not line.startswith('#'):
            above = lines[i - 1] if i else ''
            assert ('#' in line or above.startswith('#')
                    or lines[i - 1].split('#')[0].strip()), f'{name}: {line!r}'


@pytest.mark.parametrize('package', PACKAGES)
def test_package_xml_is_format_3_ament_python(package):
    root, _ = exec_depends(package)
    assert root.get('format') == '3'
    assert root.findtext('name') == package
    assert root.find('export').findtext('build_type') == 'ament_python'


@pytest.mark.parametrize('package', PACKAGES)
def test_exec_depends_cover_what_the_code_imports(package):
    _, depends = exec_depends(package)
    missing = imported_ros_packages(package) - depends
    assert not missing, (f'{package} imports {sorted(missing)} '
                         'but package.xml has no exec_depend on them')


@pytest.mark.parametrize('package', PACKAGES)
def test_setup_cfg_installs_executables_where_ros2_run_looks(package):
    config = configparser.ConfigParser()
    config.read(os.path.join(SRC, package, 'setup.cfg'))
    assert config['install']['install_scripts'] == f'$base/lib/{package}'
    assert config['develop']['script_dir'] == f'$base/lib/{package}'
    assert os.path.isfile(os.path.join(SRC, package, 'resource', package))


@pytest.mark.parametrize('package', PACKAGES)
def test_console_scripts_are_installed(package):
    with open(os.path.join(SRC, package, 'setup.py')) as stream:
        tree = ast.parse(stream.read())
    scripts = []
    for item in ast.walk(tree):
        if (isinstance(item, ast.Constant) and isinstance(item.value, str) and ' = ' in item.value
                and ':' in item.value):
            scripts.append(item.value.split(' = ')[0].strip())
    install = os.path.join(ROOT, 'install', package, 'lib', package)
    if not os.path.isdir(os.path.join(ROOT, 'install', package)):
        pytest.skip('workspace not built (scripts/emobot test builds it)')
    for script in scripts:
        assert os.access(os.path.join(install, script), os.X_OK), (
            f'{script} not installed in {install}')


# The recorder needs the .msg definitions of the types it records (it reads them at run time).
READS_DEFINITIONS = {'emobot_bag'}


@pytest.mark.parametrize('package', sorted(set(PACKAGES) - READS_DEFINITIONS))
def test_every_ros_exec_depend_is_used(package):
    _, depends = exec_depends(package)
    listed = {d for d in depends if d in ROS_MODULE_PACKAGES}
    unused = listed - imported_ros_packages(package)
    assert not unused, f'{package}/package.xml lists {sorted(unused)} but no module imports them'
