"""Not built yet: filled in by its issue."""
import sys


def main():
    print("emobot_behaviours/node: not implemented yet", file=sys.stderr)
    return 3
