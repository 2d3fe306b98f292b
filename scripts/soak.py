"""Soak benchmark: the trajectory, dynamics and hydraulics nodes at 100 Hz for N minutes.

Prints, per time window, the setpoint-to-output latency percentiles and each node's resident
memory, then the messages lost over the whole run and each node's memory growth. A benchmark,
not a test: run it after `. scripts/env.sh`, e.g. `python scripts/soak.py --minutes 30`.
"""

import argparse
import json
from pathlib import Path
import sys
import tempfile
import threading
import time

from excavator_bringup import processes
from excavator_msgs.msg import HydraulicState
import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.time import Time
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

NODES = (('excavator_hydraulics', 'hydraulics_node'), ('excavator_dynamics', 'dynamics_node'))
STAGES = {'setpoint': ('/excavator/joint_setpoints', JointTrajectory),
          'dynamics': ('/excavator/joint_torques', JointState),
          'hydraulics': ('/excavator/hydraulic_state', HydraulicState)}


def rss_mb(pid: int) -> float:
    """Resident set size of ``pid`` from /proc, in MiB (nan once it has gone)."""
    try:
        for line in Path(f'/proc/{pid}/status').read_text().splitlines():
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float('nan')


class Monitor:
    """Receive time minus setpoint stamp, per stage and stamp, from a node spun in a thread."""

    def __init__(self):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('soak_monitor', context=self.context)
        self.arrivals = {stage: {} for stage in STAGES}
        for stage, (topic, message_type) in STAGES.items():
            self.node.create_subscription(message_type, topic, self._recorder(stage), 1000)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def _recorder(self, stage):
        store = self.arrivals[stage]
        clock = self.node.get_clock()

        def record(message):
            stamp_ns = Time.from_msg(message.header.stamp).nanoseconds
            store[stamp_ns] = clock.now().nanoseconds - stamp_ns
        return record

    def close(self) -> None:
        """Stop spinning and release the context."""
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)
        self.thread.join(timeout=5.0)


def window_rows(arrivals, start_ns, window_s, rss_samples, names):
    """One row per window: setpoints, latency percentiles (ms) and mean RSS per node."""
    stamps = np.array(sorted(arrivals['hydraulics']), dtype=np.int64)
    latency_ms = np.array([arrivals['hydraulics'][s] for s in stamps]) * 1e-6
    dynamics = arrivals['dynamics']
    rows = []
    window_ns = int(window_s * 1e9)
    for begin in range(start_ns, int(stamps[-1]) + 1, window_ns):
        inside = (stamps >= begin) & (stamps < begin + window_ns)
        if not inside.any():
            continue
        p50, p95, p99 = np.percentile(latency_ms[inside], [50, 95, 99])
        dyn = np.array([dynamics[s] for s in stamps[inside] if s in dynamics]) * 1e-6
        in_window = [r for t, r in rss_samples if begin <= t < begin + window_ns]
        rss = np.nanmean(np.array(in_window), axis=0) if in_window else [np.nan] * len(names)
        rows.append({'start_min': (begin - start_ns) / 60e9, 'outputs': int(inside.sum()),
                     'p50_ms': p50, 'p95_ms': p95, 'p99_ms': p99,
                     'max_ms': float(latency_ms[inside].max()),
                     'dynamics_p99_ms': float(np.percentile(dyn, 99)) if dyn.size else np.nan,
                     'rss_mb': dict(zip(names, map(float, rss)))})
    return rows


def lost_counts(arrivals, rate_hz):
    """Setpoints the plan's stamps say were due, and how many each stage is missing."""
    setpoints = sorted(arrivals['setpoint'])
    period_ns = 1e9 / rate_hz
    due = int(round((setpoints[-1] - setpoints[0]) / period_ns)) + 1
    return {'setpoints_due': due,
            'setpoints_lost': due - len(setpoints),
            'torques_lost': sum(s not in arrivals['dynamics'] for s in setpoints),
            'hydraulics_lost': sum(s not in arrivals['hydraulics'] for s in setpoints)}


def main() -> int:
    """Run the soak and print its figures; exit code 1 if any message was lost."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--minutes', type=float, default=30.0)
    parser.add_argument('--rate-hz', type=float, default=100.0)
    parser.add_argument('--cycle-time-s', type=float, default=10.0)
    parser.add_argument('--window-s', type=float, default=60.0, help='report window [s]')
    parser.add_argument('--json', type=Path, help='also write the figures here')
    parser.add_argument('--log-dir', type=Path, help='node logs (default: a temporary dir)')
    options = parser.parse_args()
    log_dir = options.log_dir or Path(tempfile.mkdtemp(prefix='soak_'))
    log_dir.mkdir(parents=True, exist_ok=True)
    env = processes.ros_env()
    started = {}
    monitor = Monitor()
    rss_samples = []
    try:
        for package, executable in NODES:
            started[executable] = processes.start(package, executable, env=env,
                                                  log_path=log_dir / f'{executable}.log')
        time.sleep(2.0)
        started['trajectory_node'] = processes.start(
            'excavator_trajectory', 'trajectory_node', processes.ros_arguments({
                'mode': 'repeat', 'cycle_time_s': options.cycle_time_s,
                'publish_rate_hz': options.rate_hz, 'wait_for_subscribers': 2,
                'start_delay_s': 2.0}), env=env, log_path=log_dir / 'trajectory_node.log')
        names = list(started)
        print(f'soak: {options.minutes:g} min at {options.rate_hz:g} Hz, logs in {log_dir}',
              flush=True)
        deadline = time.monotonic() + 10.0 + options.minutes * 60.0
        while time.monotonic() < deadline:
            if any(p.poll() is not None for p in started.values()):
                print('soak: a node exited early', {n: p.poll() for n, p in started.items()})
                return 2
            now_ns = monitor.node.get_clock().now().nanoseconds
            rss_samples.append((now_ns, [rss_mb(started[n].pid) for n in names]))
            time.sleep(min(5.0, max(deadline - time.monotonic(), 0.0)))
        started['trajectory_node'].stop()
        time.sleep(2.0)  # the last outputs drain
    finally:
        for process in reversed(list(started.values())):
            process.stop()
        monitor.close()

    arrivals = monitor.arrivals
    start_ns = min(arrivals['setpoint'])
    rows = window_rows(arrivals, start_ns, options.window_s, rss_samples, names)
    lost = lost_counts(arrivals, options.rate_hz)
    print(f"{'window':>8} {'outputs':>8} {'p50 ms':>7} {'p95 ms':>7} {'p99 ms':>7} "
          f"{'max ms':>7} {'dyn p99':>7}  " + '  '.join(f'{n} MiB' for n in names))
    for row in rows:
        print(f"{row['start_min']:7.1f}m {row['outputs']:8d} {row['p50_ms']:7.2f} "
              f"{row['p95_ms']:7.2f} {row['p99_ms']:7.2f} {row['max_ms']:7.1f} "
              f"{row['dynamics_p99_ms']:7.2f}  "
              + '  '.join(f"{row['rss_mb'][n]:>{len(n) + 4}.1f}" for n in names))
    growth = {n: rows[-1]['rss_mb'][n] - rows[min(1, len(rows) - 1)]['rss_mb'][n]
              for n in names}
    print('lost:', ', '.join(f'{k} {v}' for k, v in lost.items()))
    print('RSS growth from the second window to the last (MiB):',
          ', '.join(f'{n} {g:+.2f}' for n, g in growth.items()))
    if options.json:
        options.json.write_text(json.dumps({'rows': rows, 'lost': lost, 'rss_growth_mb': growth,
                                            'minutes': options.minutes,
                                            'rate_hz': options.rate_hz}, indent=1))
    return 1 if any(v for k, v in lost.items() if k != 'setpoints_due') else 0


if __name__ == '__main__':
    sys.exit(main())
