"""Not built yet: filled in by its issue."""
import sys


def main():
    print("emobot_bag/recover: not implemented yet", file=sys.stderr)
    return 3
