"""Where a live run can be found by the tools started beside it.

A run leases a DDS domain of its own (emobot_bringup.domains), so a tool started
in another terminal (teleop_reward, a probe) would not hear it without being
told the domain. While it runs, a run records itself in LIVE_DIR
(`<domain>.json`: the domain, the discovery range, the run directory, the
runner's pid and its start time; a run of a part of the graph, `run --nodes`,
writes `<domain>.<pid>.json` with its nodes) and links `runs/latest` to its run directory.
`scripts/emobot exec` joins the newest live run through `python -m
emobot_bringup.live_runs env`, unless a domain is chosen: `--domain-id N`, or
ROS_DOMAIN_ID set in the environment (a ROS user's own setting, which is kept).

A record is live while its runner's process exists; records of runners that are
gone (a SIGKILLed run cannot remove its own) and unreadable ones are skipped.
EMOBOT_LIVE_DIR moves LIVE_DIR (tests keep their runs apart from the host's).
"""
import argparse
import json
import os
import shlex
import sys
import time

from emobot_common.files import write_json_atomic
from emobot_common.pids import alive

LIVE_DIR_ENV = 'EMOBOT_LIVE_DIR'
DEFAULT_LIVE_DIR = '/tmp/emobot-domains/live'


def live_dir() -> str:
    return os.environ.get(LIVE_DIR_ENV) or DEFAULT_LIVE_DIR


def record(domain_id: int, discovery: str, run_dir: str, nodes=None) -> str:
    """Record a starting run (this process is its runner); returns the record's path.

    A run of a part of the graph (`nodes`, `run --nodes`) shares its domain with
    the other parts, so each part has a record of its own (`<domain>.<pid>.json`)."""
    directory = live_dir()
    os.makedirs(directory, exist_ok=True)
    name = f'{domain_id}.json' if nodes is None else f'{domain_id}.{os.getpid()}.json'
    path = os.path.join(directory, name)
    entry = {'domain_id': domain_id, 'discovery': discovery, 'run_dir': run_dir,
             'pid': os.getpid(), 'started': time.time()}
    if nodes is not None:
        entry['nodes'] = list(nodes)
    write_json_atomic(path, entry, indent=2)
    return path


def forget(path: str) -> None:
    """Remove a run's record, if it is still this process's."""
    try:
        with open(path) as stream:
            mine = json.load(stream).get('pid') == os.getpid()
        if mine:
            os.unlink(path)
    except (OSError, ValueError, AttributeError):
        pass


def link_latest(run_dir: str) -> None:
    """Point `latest` beside the run directory at it (atomically: a reader never sees no link)."""
    parent, name = os.path.split(run_dir.rstrip(os.sep))
    tmp = os.path.join(parent, f'.latest.{os.getpid()}')
    try:
        if os.path.lexists(tmp):
            os.unlink(tmp)
        os.symlink(name, tmp)
        os.replace(tmp, os.path.join(parent, 'latest'))
    except OSError:
        pass            # a convenience: a run does not fail for want of it


def live_runs() -> list:
    """The records of the runs whose runner is alive, newest first."""
    runs = []
    try:
        names = os.listdir(live_dir())
    except OSError:
        return runs
    for name in names:
        if not name.endswith('.json'):
            continue
        try:
            with open(os.path.join(live_dir(), name)) as stream:
                entry = json.load(stream)
            if isinstance(entry.get('domain_id'), int) and isinstance(entry.get('pid'), int) \
                    and alive(entry['pid']):
                runs.append(entry)
        except (OSError, ValueError, AttributeError):
            continue
    return sorted(runs, key=lambda entry: entry.get('started', 0.0), reverse=True)


def join(domain_id=None, environ=None):
    """(environment assignments, message) for a tool that should join a run.

    An explicit domain (`domain_id`, or ROS_DOMAIN_ID in `environ`) is kept;
    otherwise the newest live run is joined, with its discovery range."""
    environ = os.environ if environ is None else environ
    runs = live_runs()
    if domain_id is not None:
        return {'ROS_DOMAIN_ID': str(domain_id)}, f'ROS_DOMAIN_ID={domain_id} (--domain-id)'
    if environ.get('ROS_DOMAIN_ID'):
        message = f"ROS_DOMAIN_ID={environ['ROS_DOMAIN_ID']} from the environment"
        others = [r for r in runs if str(r['domain_id']) != environ['ROS_DOMAIN_ID']]
        if others and len(others) == len(runs):
            message += (f"; the newest live run ({others[0]['run_dir']}) is on "
                        f"{others[0]['domain_id']}: unset ROS_DOMAIN_ID, or give --domain-id "
                        f"{others[0]['domain_id']}")
        return {}, message
    if not runs:
        return {}, 'no live run found on this machine: ROS_DOMAIN_ID is the default, 0'
    newest = runs[0]
    assignments = {
        'ROS_DOMAIN_ID': str(newest['domain_id']),
        'ROS_AUTOMATIC_DISCOVERY_RANGE': str(newest.get('discovery', 'localhost')).upper()
    }
    message = f"joined the run {newest['run_dir']} (ROS_DOMAIN_ID={newest['domain_id']})"
    if len(runs) > 1:
        message += f'; {len(runs) - 1} older live run(s): give --domain-id to join another'
    return assignments, message


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog='python -m emobot_bringup.live_runs',
        description='the live runs on this machine, for tools that join one')
    sub = parser.add_subparsers(dest='command', required=True)
    env = sub.add_parser(
        'env', help='shell assignments that join the newest live run (message on stderr)')
    env.add_argument('--domain-id', type=int, default=None)
    sub.add_parser('list', help='the live runs, newest first')
    args = parser.parse_args(argv)
    if args.command == 'list':
        for entry in live_runs():
            print(f"{entry['domain_id']:4d}  {entry['run_dir']}")
        return 0
    assignments, message = join(args.domain_id)
    print(f'emobot: {message}', file=sys.stderr)
    for name, value in assignments.items():
        print(f'export {name}={shlex.quote(value)}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
