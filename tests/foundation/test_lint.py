"""The repository lints clean: ruff (pinned in requirements.txt) with its ruff.toml."""
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def ruff(*args, stdin=None):
    return subprocess.run([sys.executable, '-m', 'ruff', 'check', '--no-cache', *args], cwd=ROOT,
                          input=stdin, capture_output=True, text=True, timeout=300)


def test_the_repository_passes_ruff():
    result = ruff()
    assert result.returncode == 0, result.stdout + result.stderr


def test_the_configuration_sorts_imports_and_finds_unused_ones():
    source = ('import sys\nimport os\n\nfrom emobot_common import contract\nimport numpy\n\n'
              'print(sys, os, numpy)\n')
    result = ruff('--stdin-filename', 'src/emobot_common/emobot_common/example.py', '-',
                  stdin=source)
    assert result.returncode == 1
    assert 'I001' in result.stdout and 'F401' in result.stdout, result.stdout + result.stderr


def test_the_configuration_refuses_a_line_over_99_characters():
    """ament_flake8's limit: 99 characters pass, 100 do not."""
    def check(length):
        line = 'x = ' + repr('a' * (length - 6))
        assert len(line) == length
        return ruff('--stdin-filename', 'src/emobot_common/emobot_common/example.py', '-',
                    stdin=line + '\n')

    assert check(99).returncode == 0, check(99).stdout
    result = check(100)
    assert result.returncode == 1 and 'E501' in result.stdout, result.stdout + result.stderr
