"""The repository lints clean: ruff (pinned in requirements.txt) with the repository's ruff.toml."""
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
    source = 'import sys\nimport os\n\nfrom emobot_common import contract\nimport numpy\n\nprint(sys, os, numpy)\n'
    result = ruff('--stdin-filename', 'src/emobot_common/emobot_common/example.py', '-',
                  stdin=source)
    assert result.returncode == 1
    assert 'I001' in result.stdout and 'F401' in result.stdout, result.stdout + result.stderr
