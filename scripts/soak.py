#!/usr/bin/env python3
"""Soak the stack: its whole chain for minutes at a rate, lost setpoints and memory over time.

By default two runs, each a fresh start of the stack's publishing nodes (its declaration, as the
benchmark starts them) with the default executor: 30 min at 100 Hz, then 10 min at 1 kHz. Each
window prints the setpoints due on the stamp grid, those the last output did not answer, the
stamp -> last output latency and each node's resident memory; each run ends with the total
lost and, per node, the RSS slope fitted after the first window with its 95 % bound: memory is
flat when the growth that bound allows over the run stays under ``--rss-growth-limit-mib``.
A benchmark, not a test: e.g. `python scripts/soak.py --minutes 2 1` for a short one.
"""

import argparse
import json
from pathlib import Path
import sys
import tempfile
import time

from excavator_ros_common.node_main import DEFAULT_EXECUTOR, EXECUTORS
from excavator_ros_common.topics import qualified
import numpy as np
from stack_probe import (
    chain, last_output, load_text, lost_and_latency, Probe, rss_mib, start_chain, stop_all,
    streams, watched)

# Outputs of a setpoint may arrive this long after the window its stamp falls in closed.
DRAIN_NS = 5_000_000_000


def rss_slope(samples) -> tuple[float, float]:
    """Return the least-squares RSS slope [MiB/min] of (minute, MiB) samples and 2 std errors."""
    minutes, mib = np.array(samples, dtype=float).T
    if minutes.size < 3:
        return float('nan'), float('nan')
    slope, intercept = np.polyfit(minutes, mib, 1)
    residual = mib - (slope * minutes + intercept)
    error = np.sqrt(residual @ residual / (minutes.size - 2)
                    / np.sum((minutes - minutes.mean()) ** 2))
    return float(slope), float(2.0 * error)


def soak(minutes: float, rate_hz: float, args, log_dir: Path) -> dict:
    """Run the stack for ``minutes`` at ``rate_hz``; print its windows; return its figures."""
    nodes = chain()
    setpoints, output = qualified(streams(nodes[0])[0].topic), last_output(nodes)
    names = [node.executable for node in nodes]
    probe = Probe(watched(nodes))
    started, rows, rss = [], [], {name: [] for name in names}
    totals = {'due': 0, 'lost': 0}
    print(f'\nsoak: {minutes:g} min at {rate_hz:g} Hz, executor {args.executor}, '
          f'{load_text()}', flush=True)
    print(f"{'until':>7} {'due':>7} {'lost':>6} {'p50 ms':>7} {'p99 ms':>7}  "
          + '  '.join(f'{name} MiB' for name in names))
    try:
        start_chain('stack', args.executor, rate_hz, probe, log_dir, started)
        begin_ns = time.time_ns()
        for topic in probe.arrivals:
            probe.take(topic, begin_ns)  # the start-up's, before every node answered
        end_ns = begin_ns + int(minutes * 60e9)
        next_window_ns = begin_ns + int(args.window_s * 1e9)
        while next_window_ns <= end_ns:
            if any(process.poll() is not None for process in started):
                raise RuntimeError(f'a node ended early; logs in {log_dir}')
            now_ns = time.time_ns()
            for name, process in zip(names, started):
                rss[name].append(((now_ns - begin_ns) / 60e9, rss_mib(process.pid)))
            if now_ns >= next_window_ns + DRAIN_NS:
                rows.append(_window(probe, setpoints, output, next_window_ns, rate_hz, totals,
                                    (next_window_ns - begin_ns) / 60e9, rss))
                next_window_ns += int(args.window_s * 1e9)
            time.sleep(args.sample_s)
    finally:
        stop_all(started)
        probe.close()
    growth = {}
    for name in names:
        after_first = [(m, v) for m, v in rss[name] if m >= args.window_s / 60.0]
        slope, bound = rss_slope(after_first)
        growth[name] = {'slope_mib_per_min': slope, 'bound_mib_per_min': bound,
                        'growth_bound_mib': (abs(slope) + bound) * minutes}
    flat = all(g['growth_bound_mib'] < args.rss_growth_limit_mib for g in growth.values())
    print(f"lost {totals['lost']} of {totals['due']} setpoints due; RSS slope per node after "
          'the first window (MiB/min, 95 % bound; growth the bound allows over the run):')
    for name, g in growth.items():
        print(f"  {name:16s} {g['slope_mib_per_min']:+.4f} +- {g['bound_mib_per_min']:.4f}"
              f" -> {g['growth_bound_mib']:.2f} MiB")
    print(f"memory {'flat' if flat else 'NOT flat'} (limit {args.rss_growth_limit_mib:g} MiB)")
    return {'minutes': minutes, 'rate_hz': rate_hz, 'rows': rows, 'rss_growth': growth,
            'flat': flat, **totals}


def _window(probe, setpoints, output, before_ns, rate_hz, totals, minute, rss) -> dict:
    """Take the probe's arrivals stamped before ``before_ns``, print and return their row."""
    taken = probe.take(setpoints, before_ns)
    outputs = probe.take(output, before_ns)
    for topic in probe.arrivals:
        if topic not in (setpoints, output):
            probe.take(topic, before_ns)  # kept for start-up only; memory stays bounded
    due, lost, latency_ns = lost_and_latency(taken, outputs, rate_hz)
    totals['due'] += due
    totals['lost'] += lost
    p50, p99 = (np.percentile(latency_ns, [50, 99]) * 1e-6 if latency_ns.size
                else (float('nan'),) * 2)
    memory = {name: samples[-1][1] for name, samples in rss.items()}
    print(f'{minute:7.1f} {due:7d} {lost:6d} {p50:7.2f} {p99:7.2f}  '
          + '  '.join(f'{memory[name]:>{len(name) + 4}.1f}' for name in memory), flush=True)
    return {'minute': minute, 'due': due, 'lost': lost, 'p50_ms': p50, 'p99_ms': p99,
            'rss_mib': memory}


def main() -> int:
    """Run the soaks and print their figures; exit code 1 if any was lost or memory grew."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--minutes', type=float, nargs='+', default=[30.0, 10.0],
                        help='duration of each run (default 30 10)')
    parser.add_argument('--rate-hz', type=float, nargs='+', default=[100.0, 1000.0],
                        help='setpoint rate of each run (default 100 1000)')
    parser.add_argument('--executor', choices=list(EXECUTORS), default=DEFAULT_EXECUTOR)
    parser.add_argument('--window-s', type=float, default=60.0, help='report window [s]')
    parser.add_argument('--sample-s', type=float, default=5.0, help='RSS sampling period [s]')
    parser.add_argument('--rss-growth-limit-mib', type=float, default=2.0)
    parser.add_argument('--json', type=Path, help='also write the figures here')
    parser.add_argument('--log-dir', type=Path, help='node logs (default: a temporary dir)')
    args = parser.parse_args()
    if len(args.minutes) != len(args.rate_hz):
        parser.error('give as many --minutes as --rate-hz')
    log_dir = args.log_dir or Path(tempfile.mkdtemp(prefix='soak_'))
    log_dir.mkdir(parents=True, exist_ok=True)
    print(f'soak: logs in {log_dir}')
    try:
        runs = [soak(minutes, rate, args, log_dir)
                for minutes, rate in zip(args.minutes, args.rate_hz)]
    except RuntimeError as error:
        print(f'soak: FAILED: {error}', file=sys.stderr)
        return 2
    if args.json:
        args.json.write_text(json.dumps(runs, indent=1))
    return 0 if all(run['lost'] == 0 and run['flat'] for run in runs) else 1


if __name__ == '__main__':
    sys.exit(main())
