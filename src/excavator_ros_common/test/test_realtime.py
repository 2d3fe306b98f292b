"""use_fifo: every thread of the process, the ones started before and after, or a clear refusal.

The priorities are read back from the kernel (sched_getscheduler / sched_getparam per thread),
in a child process so that pytest itself keeps normal scheduling.
"""

import json
import os
import subprocess
import sys
import textwrap

from excavator_ros_common import realtime
import pytest

CHILD = textwrap.dedent("""
    import json, threading
    from excavator_ros_common.realtime import fifo_priorities, use_fifo
    stop = threading.Event()
    before = threading.Thread(target=stop.wait)
    before.start()
    refusal = use_fifo({priority})
    after = threading.Thread(target=stop.wait)
    after.start()
    print(json.dumps({{'refusal': refusal, 'priorities': list(fifo_priorities().values())}}))
    stop.set()
""")


def _child(priority: int) -> dict:
    done = subprocess.run([sys.executable, '-c', CHILD.format(priority=priority)],
                          capture_output=True, text=True, timeout=60, check=True)
    return json.loads(done.stdout)


def test_priority_zero_leaves_every_thread_under_normal_scheduling():
    result = _child(0)
    assert result == {'refusal': '', 'priorities': [0, 0, 0]}


def test_a_priority_reaches_every_thread_started_before_and_after_it():
    result = _child(7)
    if result['refusal']:
        pytest.skip(f'this machine refuses SCHED_FIFO: {result["refusal"]}')
    assert result['priorities'] == [7, 7, 7]


def test_a_refusal_names_the_parameter_and_the_remedy_and_changes_nothing(monkeypatch):
    def refuse(*_):
        raise PermissionError(1, 'Operation not permitted')

    monkeypatch.setattr(realtime.os, 'sched_setscheduler', refuse)
    refusal = realtime.use_fifo(20)
    assert refusal.startswith('realtime_priority 20: refused by the OS')
    assert 'ulimit -r' in refusal and 'normal scheduling kept' in refusal
    assert set(realtime.fifo_priorities().values()) == {0}


def test_a_thread_that_ended_meanwhile_is_skipped(monkeypatch):
    ended = max(realtime.thread_ids()) + 1_000_000
    set_for = []

    def record(thread_id, *_):
        if thread_id == ended:
            raise ProcessLookupError(3, 'No such process')
        set_for.append(thread_id)

    monkeypatch.setattr(realtime, 'thread_ids', lambda: [ended, os.getpid()])
    monkeypatch.setattr(realtime.os, 'sched_setscheduler', record)
    assert realtime.use_fifo(5) == ''
    assert set_for == [os.getpid()]
