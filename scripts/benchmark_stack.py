#!/usr/bin/env python3
"""Benchmark the live stack, trajectory -> dynamics -> hydraulics as processes; print figures.

For each executor (the nodes' ``executor`` parameter) and each rate: setpoints expected on the
stamp grid, seen here and answered by ``/excavator/hydraulic_state`` (matched by stamp), the
latency from a setpoint's stamp to the arrival here of its setpoint and of its hydraulics output
(p50, p99, max), and each node's CPU share of one core from ``/proc/<pid>/stat`` over the
measuring window. Goals: no loss and p99 under 2 ms at 1 kHz, CPU under 5 % per node at 100 Hz.
The load average is printed with every figure: other work on the machine moves them.
"""

import argparse
import os
from pathlib import Path
import sys
import tempfile
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from excavator_bringup import processes
from excavator_msgs.msg import HydraulicState
from excavator_ros_common.node_main import EXECUTORS, make_executor
import numpy as np
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from trajectory_msgs.msg import JointTrajectory

SETPOINT_TOPIC = '/excavator/joint_setpoints'
OUTPUT_TOPIC = '/excavator/hydraulic_state'
NODES = (('excavator_dynamics', 'dynamics_node'), ('excavator_hydraulics', 'hydraulics_node'),
         ('excavator_trajectory', 'trajectory_node'))
# Cumulative counters read from the nodes' last /diagnostics once the setpoints have stopped.
COUNTERS = (('dynamics_node: setpoints', 'answered_count', 'dynamics answered'),
            ('hydraulics_node: inputs', 'answered_count', 'hydraulics answered'),
            ('hydraulics_node: inputs', 'unpaired_dropped_count', 'hydraulics unpaired dropped'))
CLOCK_TICKS_S = os.sysconf('SC_CLK_TCK')


class Probe:
    """Records the arrival time of every setpoint and hydraulics output, keyed by stamp."""

    def __init__(self, executor_name: str):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('benchmark_probe', context=self.context)
        self.setpoints = {}
        self.outputs = {}
        self.counters = {}
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        self.node.create_subscription(JointTrajectory, SETPOINT_TOPIC,
                                      lambda m: self._record(self.setpoints, m), qos)
        self.node.create_subscription(HydraulicState, OUTPUT_TOPIC,
                                      lambda m: self._record(self.outputs, m), qos)
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics, 10)
        self.executor = make_executor(executor_name, context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    @staticmethod
    def _record(table: dict, message) -> None:
        arrival_ns = time.time_ns()
        table[message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec] = \
            arrival_ns

    def _on_diagnostics(self, message) -> None:
        for status in message.status:
            for key in status.values:
                self.counters[status.name, key.key] = key.value

    def _spin(self) -> None:
        try:
            while rclpy.ok(context=self.context):
                self.executor.spin_once(timeout_sec=0.2)
        except rclpy.executors.ExternalShutdownException:
            pass

    def close(self) -> None:
        """Stop spinning and release the context."""
        rclpy.try_shutdown(context=self.context)
        self.thread.join(timeout=5.0)
        self.executor.shutdown()
        self.node.destroy_node()


def cpu_seconds(pid: int) -> float:
    """Return the user plus system CPU time of ``pid`` so far (fields 14 and 15 of stat)."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS_S


def machine_busy_s() -> float:
    """Return the CPU seconds all cores have spent busy so far, from ``/proc/stat``."""
    first_line = Path('/proc/stat').read_text().split('\n', 1)[0]
    user, nice, system, idle, iowait, *rest = map(int, first_line.split()[1:])
    return (user + nice + system + sum(rest[:3])) / CLOCK_TICKS_S


def load_text() -> str:
    return 'load {:.2f} {:.2f} {:.2f}'.format(*os.getloadavg())


def wait_until(condition, timeout_s: float, started) -> bool:
    """Poll ``condition``; False on timeout or as soon as a started process has ended."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        if any(process.poll() is not None for process in started):
            return False
        time.sleep(0.05)
    return condition()


def percentiles_ms(latencies_ns) -> str:
    if len(latencies_ns) == 0:
        return 'no samples'
    p50, p99 = np.percentile(latencies_ns, [50, 99]) * 1e-6
    return f'p50 {p50:6.3f} ms  p99 {p99:6.3f} ms  max {np.max(latencies_ns) * 1e-6:7.3f} ms'


def run_stack(executor: str, rate_hz: float, args, log_dir: Path) -> bool:
    """Start the stack with ``executor``, measure one window at ``rate_hz``; False on failure."""
    env = processes.ros_env()
    print(f'\nexecutor {executor}, {rate_hz:g} Hz, {args.duration_s:g} s window '
          f'after {args.warmup_s:g} s warm-up ({load_text()} at start)', flush=True)
    probe = Probe(args.probe_executor)
    started = []
    try:
        for package, executable in NODES:
            parameters = {'executor': executor}
            if executable == 'trajectory_node':
                parameters.update(mode='repeat', cycle_time_s=10.0, publish_rate_hz=rate_hz,
                                  wait_for_subscribers=2, start_delay_s=2.0)
            log_path = log_dir / f'{executor}_{rate_hz:g}hz_{executable}.log'
            started.append(processes.start(package, executable,
                                           processes.ros_arguments(parameters), env=env,
                                           log_path=log_path))
        if not wait_until(lambda: probe.outputs, 60.0, started):
            print('  FAILED: no hydraulics output arrived; logs in', log_dir)
            return False
        first_ns = min(probe.setpoints)
        window_ns = (first_ns + int(args.warmup_s * 1e9),
                     first_ns + int((args.warmup_s + args.duration_s) * 1e9))
        wait_until(lambda: time.time_ns() >= window_ns[0], args.warmup_s + 5.0, started)
        cpu_start = [cpu_seconds(process.pid) for process in started]
        probe_start, busy_start = cpu_seconds(os.getpid()), machine_busy_s()
        wall_start = time.monotonic()
        load_start = load_text()
        ended = not wait_until(lambda: time.time_ns() >= window_ns[1], args.duration_s + 5.0,
                               started)
        cpu_end = [cpu_seconds(process.pid) for process in started if process.poll() is None]
        probe_s, busy_s = cpu_seconds(os.getpid()), machine_busy_s()
        wall_s = time.monotonic() - wall_start
        load_end = load_text()
        crashed = [process.command[0].rsplit('/', 1)[1] for process in started
                   if process.poll() is not None]
        started[-1].stop()  # no more setpoints; the last ones drain, then diagnostics report
        time.sleep(args.grace_s + 1.5)
    finally:
        for process in reversed(started):
            process.stop()
        probe.close()
    if ended or crashed:
        print(f'  FAILED: {", ".join(crashed) or "a node"} ended during the run; logs in',
              log_dir)
        return False
    report(probe, window_ns, rate_hz)
    print(f'  load average at window start: {load_start}, at end: {load_end}')
    for (_, executable), before, after in zip(NODES, cpu_start, cpu_end):
        print(f'  CPU {executable:16s} {100.0 * (after - before) / wall_s:6.1f} % of one core')
    print(f'  CPU {"this probe":16s} {100.0 * (probe_s - probe_start) / wall_s:6.1f} %; '
          f'whole machine busy {100.0 * (busy_s - busy_start) / wall_s:.0f} % of '
          f'{100 * os.cpu_count()} %')
    counters = ', '.join(f'{label} {probe.counters.get((status, key), "?")}'
                         for status, key, label in COUNTERS)
    print(f'  whole run: setpoints seen here {len(probe.setpoints)}, {counters}')
    return True


def report(probe: Probe, window_ns, rate_hz: float) -> None:
    """Print loss and latency for the setpoints stamped inside the window."""
    period_ns = 1e9 / rate_hz
    setpoints = {s: a for s, a in probe.setpoints.items() if window_ns[0] <= s < window_ns[1]}
    outputs = {s: a for s, a in probe.outputs.items() if window_ns[0] <= s < window_ns[1]}
    stamps = np.array(sorted(setpoints), dtype=np.int64)
    expected = int(round((stamps[-1] - stamps[0]) / period_ns)) + 1 if stamps.size else 0
    answered = [s for s in stamps if s in outputs]
    lost = len(stamps) - len(answered)
    print(f'  setpoints on the grid {expected}, seen here {len(stamps)}, answered by '
          f'{OUTPUT_TOPIC} {len(answered)}: lost {lost}'
          f'{"" if len(outputs) == len(answered) else ", outputs without a setpoint seen"}')
    to_setpoint = np.array([setpoints[s] - s for s in stamps], dtype=np.int64)
    to_output = np.array([outputs[s] - s for s in answered], dtype=np.int64)
    print(f'  stamp -> setpoint here:  {percentiles_ms(to_setpoint)}')
    through = np.array([outputs[s] - setpoints[s] for s in answered], dtype=np.int64)
    print(f'  stamp -> hydraulics out: {percentiles_ms(to_output)}')
    print(f'  setpoint here -> out:    {percentiles_ms(through)}')


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--duration-s', type=float, default=60.0,
                        help='measuring window per run (default 60)')
    parser.add_argument('--rate-hz', type=float, nargs='+', default=[1000.0, 100.0],
                        help='setpoint rates, one run each (default 1000 100)')
    parser.add_argument('--executor', choices=[*EXECUTORS, 'both'], default='both',
                        help="the nodes' executor (default both, one after the other)")
    parser.add_argument('--probe-executor', choices=list(EXECUTORS), default='events',
                        help="executor of this process's measuring subscriber")
    parser.add_argument('--warmup-s', type=float, default=3.0)
    parser.add_argument('--grace-s', type=float, default=1.0)
    parser.add_argument('--log-dir', type=Path, default=None,
                        help='node logs (default: a new temporary directory)')
    args = parser.parse_args()
    log_dir = args.log_dir or Path(tempfile.mkdtemp(prefix='benchmark_stack_'))
    log_dir.mkdir(parents=True, exist_ok=True)
    executors = list(EXECUTORS) if args.executor == 'both' else [args.executor]
    print(f'{os.cpu_count()} CPUs, ROS_DOMAIN_ID {os.environ.get("ROS_DOMAIN_ID")}, probe '
          f'executor {args.probe_executor}, node logs in {log_dir}')
    ok = [run_stack(executor, rate, args, log_dir) for executor in executors
          for rate in args.rate_hz]
    return 0 if all(ok) else 1


if __name__ == '__main__':
    sys.exit(main())
