"""Real-time scheduling on request: every thread of the process under SCHED_FIFO.

A node's setpoint path runs through several threads (the executor's, the middleware's receive
and event threads), so all of them get the priority; threads started later inherit it from the
thread that starts them. Under normal scheduling a busy process on the same core takes turns
with them, and at 1 kHz a chain that waits its turn queues setpoints (README, Benchmarks).
Linux only. It needs CAP_SYS_NICE or an rtprio limit of at least the priority (``ulimit -r``;
``/etc/security/limits.conf``, as for ros2_control's real-time setup); the kernel's real-time
throttling (``sched_rt_runtime_us``: 95 % of each period by default) still leaves normal tasks
a share of the CPU time.
"""

import os

# 0 keeps the normal scheduler; 1..99 are SCHED_FIFO's priorities on Linux.
NORMAL_SCHEDULING = 0
MAX_PRIORITY = 99


def thread_ids(pid='self') -> list[int]:
    """Return the kernel ids of the threads of process ``pid`` (this one by default)."""
    return [int(name) for name in os.listdir(f'/proc/{pid}/task')]


def use_fifo(priority: int) -> str:
    """Put every thread of this process under SCHED_FIFO at ``priority``; return why not, or ''.

    ``priority`` 0 changes nothing. A thread that ends meanwhile is skipped.
    """
    if priority == NORMAL_SCHEDULING:
        return ''
    try:
        for thread_id in thread_ids():
            try:
                os.sched_setscheduler(thread_id, os.SCHED_FIFO, os.sched_param(priority))
            except ProcessLookupError:
                continue
    except PermissionError:
        return (f'realtime_priority {priority}: refused by the OS (needs CAP_SYS_NICE or an '
                f'rtprio limit of at least {priority}, ulimit -r); normal scheduling kept')
    return ''


def fifo_priorities(pid='self') -> dict[int, int]:
    """Return {thread id: SCHED_FIFO priority} of process ``pid``, 0 for a thread not under it."""
    priorities = {}
    for thread_id in thread_ids(pid):
        try:
            fifo = os.sched_getscheduler(thread_id) == os.SCHED_FIFO
            priorities[thread_id] = os.sched_getparam(thread_id).sched_priority if fifo else 0
        except ProcessLookupError:
            continue
    return priorities
