#!/usr/bin/env python3
"""Benchmark the live stack against its floor, relays of the same topology; print both, and ratios.

For each executor and rate, in one invocation: the floor (a relay_node per node of the stack's
declaration: the same topics, message types and messages per setpoint, no computation, each
its own process with the same executor), the raw floor (the same relays taking and sending
serialized bytes, as the stack's nodes do), then the stack itself. Each node is started once
the node before it answers, so its start-up (process start -> first answer, goal under 2 s) is
measured.
Over the measuring window: the setpoints lost (stamps on the grid not answered by the last
output), stamp -> last output latency (p50, p99, max), and each process's CPU share of one core
from /proc. ``--load`` runs a CPU hog pinned to one core meanwhile (bounded in time, stopped with
its process group). The load average is printed with every figure: other work moves them.
``--realtime-priority N`` gives every node and relay ``-p realtime_priority:=N`` and puts this
process (the probe) under SCHED_FIFO at N too; the hog keeps normal scheduling.
"""

import argparse
import os
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import time

from excavator_ros_common.node_main import DEFAULT_EXECUTOR, EXECUTORS
from excavator_ros_common.realtime import MAX_PRIORITY, NORMAL_SCHEDULING, use_fifo
from excavator_ros_common.topics import qualified
import numpy as np
from stack_probe import (
    chain, cpu_seconds, KINDS, last_output, load_text, lost_and_latency, Probe, start_chain,
    stop_all, streams, watched)

HOG = ('import os, sys, time\n'
       'os.sched_setaffinity(0, {int(sys.argv[1])})\n'
       'os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))\n'
       'deadline = time.monotonic() + float(sys.argv[2])\n'
       'while time.monotonic() < deadline:\n'
       '    pass\n')


def start_hog(core: int, bound_s: float) -> subprocess.Popen:
    """Start a busy loop pinned to ``core`` that ends by itself after ``bound_s``."""
    return subprocess.Popen([sys.executable, '-c', HOG, str(core), str(bound_s)],
                            start_new_session=True)


def stop_hog(hog: subprocess.Popen) -> None:
    """Stop the hog's process group (SIGKILL: it holds nothing)."""
    try:
        os.killpg(hog.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    hog.wait()


def measure(kind: str, executor: str, rate_hz: float, args, log_dir: Path) -> dict:
    """Start the chain (``kind``: floor or stack), measure one window; return its figures."""
    nodes = chain()
    setpoint_topic = qualified(streams(nodes[0])[0].topic)
    output_topic = last_output(nodes)
    probe = Probe(watched(nodes), args.probe_executor)
    started = []
    try:
        startup_s = start_chain(kind, executor, rate_hz, probe, log_dir, started,
                                realtime_priority=args.realtime_priority)
        window_ns = time.time_ns() + int(args.warmup_s * 1e9)
        window_ns = (window_ns, window_ns + int(args.duration_s * 1e9))
        time.sleep(args.warmup_s)  # the warm-up is wall time; figures come from the window
        cpu_start = [cpu_seconds(p.pid) for p in started]
        wall_start, load_start = time.monotonic(), load_text()
        time.sleep(args.duration_s)
        ended = [n.executable for n, p in zip(nodes, started) if p.poll() is not None]
        cpu_end = [cpu_seconds(p.pid) for p in started] if not ended else cpu_start
        wall_s, load_end = time.monotonic() - wall_start, load_text()
        started[0].stop()  # no more setpoints: the window's last ones drain
        time.sleep(args.grace_s)
    finally:
        stop_all(started)
        probe.close()
    if ended:
        raise RuntimeError(f'{", ".join(ended)} ({kind}) ended during the run; logs in {log_dir}')
    inside = {s: a for s, a in probe.arrivals[setpoint_topic].items()
              if window_ns[0] <= s < window_ns[1]}
    due, lost, latency_ns = lost_and_latency(inside, probe.arrivals[output_topic], rate_hz)
    figures = {'setpoints due': due, 'setpoints lost': lost, 'load': f'{load_start} -> {load_end}'}
    if latency_ns.size:
        p50, p99 = np.percentile(latency_ns, [50, 99]) * 1e-6
        figures.update({'stamp -> last output p50 [ms]': p50,
                        'stamp -> last output p99 [ms]': p99,
                        'stamp -> last output max [ms]': latency_ns.max() * 1e-6})
    for node, before, after in zip(nodes, cpu_start, cpu_end):
        figures[f'CPU {node.executable} [% of a core]'] = 100.0 * (after - before) / wall_s
    for name, (answered_s, constructed_s) in startup_s.items():
        figures[f'start -> first answer {name} [s]'] = answered_s
        figures[f'start -> constructed {name} [s]'] = constructed_s
    return figures


def print_table(executor: str, rate_hz: float, results: dict) -> None:
    """Print each figure of the stack beside each floor's, and their ratios."""
    stack, floors = results['stack'], [kind for kind in KINDS if kind != 'stack']
    print(f'\nexecutor {executor}, {rate_hz:g} Hz; output {last_output(chain())}')
    print(f'  {"figure":44s} {"stack":>10s}' + ''.join(
        f' {kind:>10s} {"stack/" + kind.split()[0]:>12s}' for kind in floors))
    for name in stack:
        if name == 'load':
            continue
        line = f'  {name:44s} {_text(stack[name]):>10s}'
        for kind in floors:
            base = results[kind].get(name, float('nan'))
            ratio = f'{stack[name] / base:11.1f}x' if base else f'{"-":>12s}'
            line += f' {_text(base):>10s} {ratio}'
        print(line)
    for kind in KINDS:
        print(f'  {kind}: {results[kind]["load"]} over the window')


def _text(value) -> str:
    return f'{value:.3g}' if isinstance(value, float) else str(value)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--duration-s', type=float, default=60.0,
                        help='measuring window per run (default 60)')
    parser.add_argument('--rate-hz', type=float, nargs='+', default=[1000.0, 100.0],
                        help='setpoint rates, one run each (default 1000 100)')
    parser.add_argument('--executor', choices=[*EXECUTORS, 'both'], default=DEFAULT_EXECUTOR,
                        help=f"the nodes' executor (default {DEFAULT_EXECUTOR})")
    parser.add_argument('--probe-executor', choices=list(EXECUTORS), default='events',
                        help="executor of this process's measuring subscriber")
    parser.add_argument('--warmup-s', type=float, default=3.0)
    parser.add_argument('--grace-s', type=float, default=2.0,
                        help='wait for the last outputs after the setpoints stop')
    parser.add_argument('--load', action='store_true',
                        help='run a CPU hog pinned to one core during the runs')
    parser.add_argument('--load-core', type=int, default=os.cpu_count() - 1,
                        help='the core the hog is pinned to (default the last)')
    parser.add_argument('--realtime-priority', type=int, default=NORMAL_SCHEDULING,
                        choices=range(NORMAL_SCHEDULING, MAX_PRIORITY + 1), metavar='N',
                        help='SCHED_FIFO priority of the nodes, relays and probe (default 0: '
                             'normal scheduling)')
    parser.add_argument('--log-dir', type=Path, default=None,
                        help='node logs (default: a new temporary directory)')
    args = parser.parse_args()
    log_dir = args.log_dir or Path(tempfile.mkdtemp(prefix='benchmark_stack_'))
    log_dir.mkdir(parents=True, exist_ok=True)
    executors = list(EXECUTORS) if args.executor == 'both' else [args.executor]
    runs = [(executor, rate) for executor in executors for rate in args.rate_hz]
    print(f'{os.cpu_count()} CPUs, ROS_DOMAIN_ID {os.environ.get("ROS_DOMAIN_ID")}, probe '
          f'executor {args.probe_executor}, {load_text()}, node logs in {log_dir}')
    refusal = use_fifo(args.realtime_priority)
    if refusal:
        print(f'benchmark_stack: {refusal}', file=sys.stderr)
        return 1
    if args.realtime_priority:
        print(f'realtime priority {args.realtime_priority} (SCHED_FIFO): every node, relay and '
              'the probe; the hog at normal scheduling')
    hog = None
    if args.load:
        bound_s = len(runs) * len(KINDS) * (args.warmup_s + args.duration_s + 90.0)
        hog = start_hog(args.load_core, bound_s)
        print(f'load: a busy loop pinned to core {args.load_core} (pid {hog.pid}), at most '
              f'{bound_s:.0f} s')
    try:
        for executor, rate_hz in runs:
            results = {kind: measure(kind, executor, rate_hz, args, log_dir) for kind in KINDS}
            print_table(executor, rate_hz, results)
    except RuntimeError as error:
        print(f'benchmark_stack: FAILED: {error}', file=sys.stderr)
        return 1
    finally:
        if hog is not None:
            stop_hog(hog)
    return 0


if __name__ == '__main__':
    sys.exit(main())
