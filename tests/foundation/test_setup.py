"""scripts/emobot refuses, with a message saying what to install, where the wheels cannot work."""
import glob
import os
import shutil
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TOOLS = ('bash', 'env', 'dirname', 'cat', 'sha1sum', 'grep', 'mkdir', 'flock', 'sed', 'cut',
         'find', 'sort', 'xargs', 'uname')


def bare_checkout(tmp_path, python_target=None, machine=None):
    """The entry script in a fresh checkout, with a PATH of only the given python and tools."""
    checkout = tmp_path / 'checkout'
    (checkout / 'scripts').mkdir(parents=True)
    shutil.copy(os.path.join(ROOT, 'scripts', 'emobot'), checkout / 'scripts' / 'emobot')
    shutil.copy(os.path.join(ROOT, 'requirements.txt'), checkout / 'requirements.txt')
    bin_dir = tmp_path / 'bin'
    bin_dir.mkdir()
    for tool in TOOLS:
        found = shutil.which(tool)
        if found:
            (bin_dir / tool).symlink_to(found)
    if python_target:
        (bin_dir / 'python3').symlink_to(python_target)
    if machine:
        (bin_dir / 'uname').unlink()
        (bin_dir / 'uname').write_text(f'#!/bin/sh\necho {machine}\n')
        (bin_dir / 'uname').chmod(0o755)
    return checkout, {'PATH': str(bin_dir), 'HOME': str(tmp_path)}


def python_outside_the_supported_range():
    """Any real interpreter on this machine that is not CPython 3.10-3.12."""
    candidates = [shutil.which(f'python3.{minor}') for minor in (13, 9, 8)]
    candidates += sorted(glob.glob(os.path.expanduser('~/.pyenv/versions/3.*/bin/python3.[0-9]')))
    for path in filter(None, candidates):
        if not os.access(path, os.X_OK):
            continue
        probe = subprocess.run([path, '-c', 'import sys; print(sys.version_info[1])'],
                               capture_output=True, text=True)
        if (probe.returncode == 0 and probe.stdout.strip().isdigit()
                and int(probe.stdout) not in (10, 11, 12)):
            return os.path.realpath(path)
    return None


@pytest.mark.skipif(os.path.isdir('/opt/ros/jazzy'),
                    reason='a system ROS 2 is used instead of the wheels')
def test_an_unsupported_python_is_refused_with_what_to_install(tmp_path):
    python = python_outside_the_supported_range()
    if python is None:
        pytest.skip('no Python outside 3.10-3.12 on this machine to try')
    checkout, env = bare_checkout(tmp_path, python_target=python)
    result = subprocess.run([str(checkout / 'scripts' / 'emobot'), 'test'], env=env,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert '3.10, 3.11 or 3.12' in result.stderr and 'install' in result.stderr
    assert not (checkout / '.venv').exists()


@pytest.mark.skipif(os.path.isdir('/opt/ros/jazzy'),
                    reason='a system ROS 2 is used instead of the wheels')
def test_a_machine_other_than_x86_64_is_refused(tmp_path):
    checkout, env = bare_checkout(tmp_path, python_target=shutil.which('python3'),
                                  machine='aarch64')
    result = subprocess.run([str(checkout / 'scripts' / 'emobot'), 'test'], env=env,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert 'x86-64' in result.stderr and 'aarch64' in result.stderr


@pytest.mark.slow
@pytest.mark.skipif(os.path.isdir('/opt/ros/jazzy'),
                    reason='a system ROS 2 is used instead of the wheels')
def test_a_deleted_venv_gets_its_requirements_again(tmp_path):
    """The record of the installed requirements goes with the venv: deleting .venv alone used to
    leave a new, empty venv behind a record that said everything was installed."""
    python = os.path.realpath(sys.executable)         # the interpreter of this venv: 3.10-3.12
    checkout, env = bare_checkout(tmp_path, python_target=python)
    (checkout / 'requirements.txt').write_text('# nothing to install in this test\n')
    env['PIP_NO_INDEX'] = '1'           # the (empty) install needs no network

    def setup():
        return subprocess.run([str(checkout / 'scripts' / 'emobot'), 'setup'], env=env,
                              capture_output=True, text=True, timeout=300)
    first = setup()
    assert 'installing the pinned requirements' in first.stderr, first.stderr
    assert (checkout / '.venv' / '.emobot-requirements.sha1').is_file()
    shutil.rmtree(checkout / '.venv')
    second = setup()                    # (both stop later, at colcon, which this venv lacks)
    assert 'installing the pinned requirements' in second.stderr, second.stderr
