"""Not built yet: filled in by its issue."""
import sys


def main():
    print("emobot_selector/matrix_dump: not implemented yet", file=sys.stderr)
    return 3
