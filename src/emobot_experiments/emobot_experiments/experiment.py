"""`experiment NAME [--seeds N] [--sweep KEY=V1,V2] [--ray ADDRESS]`:
run one of the paper's experiments.

Each experiment runs on the pure cores in this process and its workers (no DDS) or
as Ray tasks on a cluster (--ray), writes a JSON result and PNG figures into --out,
and prints the headline numbers.
"""
import argparse
import importlib
import json
import os
import sys

from emobot_experiments.framework import (
    ExperimentError,
    make_executor,
    parse_overrides,
    parse_sweep,
    run_experiment,
)

EXPERIMENTS = {
    'gridworld': 'emobot_experiments.gridworld',
    'hunger_learning': 'emobot_experiments.hunger_learning',
    'human_training': 'emobot_experiments.human_training',
    'emotion_learning': 'emobot_experiments.emotion_learning',
    'homeostasis': 'emobot_experiments.homeostasis',
    'clearance': 'emobot_experiments.clearance',
    'realvalued': 'emobot_experiments.realvalued',
}
"""Imported lazily: an experiment's module imports the cores it needs, and only those."""


def build_parser():
    parser = argparse.ArgumentParser(prog='experiment', description=__doc__.splitlines()[0])
    parser.add_argument('name', choices=sorted(EXPERIMENTS), help='which experiment')
    parser.add_argument('--seeds', type=int, default=None,
                        help="number of seeds (default: the experiment's own, e.g. 10)")
    parser.add_argument('--json', default=None, help='result file (default: OUT/NAME.json)')
    parser.add_argument('--out', default=None,
                        help='directory for figures (default: experiments/NAME)')
    parser.add_argument('--jobs', type=int, default=os.cpu_count() or 1,
                        help='worker processes (default: one per core)')
    parser.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                        help='override a parameter of the experiment (see --list-params)')
    parser.add_argument('--sweep', action='append', default=[], metavar='KEY=V1,V2,...',
                        help='run every point of a grid over these parameters (repeatable: the '
                             'grid is the product); the JSON holds one summary per point')
    parser.add_argument('--ray', default=None, metavar='ADDRESS',
                        help="run the tasks as Ray tasks: HOST:PORT of a cluster's head, 'auto' "
                             "(the cluster this machine has joined) or 'local' (a Ray instance "
                             "of --jobs CPUs for this run)")
    parser.add_argument('--list-params', action='store_true', help='print the parameters and exit')
    parser.add_argument('--no-progress', action='store_true', help='no progress bar on stderr')
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        module = importlib.import_module(EXPERIMENTS[args.name])
    except ImportError as error:
        print(f'experiment {args.name}: a core it needs is missing ({error})', file=sys.stderr)
        return 1
    if args.list_params:
        print(f'{module.NAME}: {module.DESCRIPTION}')
        for key, value in module.PARAMS.items():
            print(f'{key} = {value}')
        return 0
    try:
        params = parse_overrides(module.PARAMS, args.set)
        sweep = parse_sweep(module.PARAMS, args.sweep)
        both = sorted({key for key, _ in sweep} & {pair.partition('=')[0] for pair in args.set})
        if both:
            raise ExperimentError(f"{', '.join(both)}: both --set and --sweep")
        out_dir = args.out or os.path.join('experiments', args.name)
        json_path = args.json or os.path.join(out_dir, args.name + '.json')
        seeds = args.seeds if args.seeds is not None else module.DEFAULT_SEEDS
        jobs = max(args.jobs, 1)
        document = run_experiment(module, params, seeds, jobs, out_dir, json_path,
                                  progress_enabled=False if args.no_progress else None,
                                  sweep=sweep, executor=make_executor(args.ray, jobs))
    except ExperimentError as error:
        print(f'experiment {args.name}: {error}', file=sys.stderr)
        return 1
    if sweep:
        headline = [{'point': entry['point'],
                     **{key: entry[key] for key in module.HEADLINE if key in entry}}
                    for entry in document['points']]
    else:
        headline = {key: document[key] for key in module.HEADLINE if key in document}
    print(json.dumps(headline, indent=2))
    print(f'wrote {json_path}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
