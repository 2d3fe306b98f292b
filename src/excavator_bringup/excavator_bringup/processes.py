"""Start installed ROS executables in process groups of their own and stop them for sure.

Shared by the bringup command and the tests: each process gets its own session so that SIGINT
reaches it (and any children) without touching the caller, and a stuck one is killed. Each also
gets SIGTERM from the kernel when its parent dies (Linux's parent-death signal), so a parent
killed outright (SIGKILL) leaves no node running: a node stops on SIGTERM as on Ctrl-C.
"""

import ctypes
import os
from pathlib import Path
import signal
import subprocess
import time

from ament_index_python.packages import get_package_prefix, PackageNotFoundError
from excavator_bringup import dds_profile


PR_SET_PDEATHSIG = 1  # from <linux/prctl.h>
PARENT_DEATH_SIGNAL = signal.SIGTERM
_LIBC = ctypes.CDLL(None, use_errno=True)


class ExecutableNotFound(FileNotFoundError):
    """The package or its executable is not installed in any ament prefix."""


def find_executable(package: str, executable: str) -> Path:
    """Return ``<prefix>/lib/<package>/<executable>`` from the ament index."""
    try:
        prefix = Path(get_package_prefix(package))
    except PackageNotFoundError:
        raise ExecutableNotFound(
            f'package {package!r} is not in AMENT_PREFIX_PATH; build and source the workspace'
        ) from None
    path = prefix / 'lib' / package / executable
    if not os.access(path, os.X_OK):
        raise ExecutableNotFound(f'{path} is not an installed executable')
    return path


def ros_env(domain_id=None, **extra) -> dict:
    """Return this environment with DDS kept on localhost and the given domain, if any.

    The project's Fast DDS profile (``dds_profile``: discovery announced every 0.25 s) is set
    unless this environment names one already; ``extra`` may name another.
    """
    env = dds_profile.with_profile(dict(os.environ))
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    if domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(domain_id)
    env.update({key: str(value) for key, value in extra.items()})
    return env


def env_without(package: str, env=None) -> dict:
    """Return ``env`` (default ``ros_env()``) with ``package``'s install prefix off every path.

    Tools then run as on a machine that never installed ``package``.
    """
    prefix = get_package_prefix(package)
    env = dict(env or ros_env())
    for key in ('AMENT_PREFIX_PATH', 'CMAKE_PREFIX_PATH', 'PYTHONPATH', 'LD_LIBRARY_PATH'):
        env[key] = os.pathsep.join(path for path in env.get(key, '').split(os.pathsep)
                                   if not path.startswith(prefix))
    return env


def ros_arguments(parameters=None, remappings=None) -> list[str]:
    """Return ``--ros-args`` with ``-p name:=value`` and ``-r from:=to`` for each item."""
    arguments = ['--ros-args']
    for name, value in (parameters or {}).items():
        arguments += ['-p', f'{name}:={_parameter_text(value)}']
    for source, target in (remappings or {}).items():
        arguments += ['-r', f'{source}:={target}']
    return arguments if len(arguments) > 1 else []


def _parameter_text(value) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)):
        return '[' + ','.join(_parameter_text(item) for item in value) + ']'
    if isinstance(value, str):
        return "'" + value + "'"
    return repr(value)


def _parent_death_signal(parent_pid: int):
    """Return a ``preexec_fn`` that asks for SIGTERM on the parent's death, even if it is past.

    The kernel sends it when the thread that started the child ends, so start children from a
    thread that lives as long as they should (the main thread).
    """
    def set_in_child():
        _LIBC.prctl(PR_SET_PDEATHSIG, int(PARENT_DEATH_SIGNAL), 0, 0, 0)
        if os.getppid() != parent_pid:  # the parent died before prctl: nobody will signal
            os._exit(128 + PARENT_DEATH_SIGNAL)
    return set_in_child


class ManagedProcess:
    """One started executable, its log file, and the means to stop its whole process group."""

    def __init__(self, command, env=None, log_path=None, cwd=None):
        self.command = [str(part) for part in command]
        self.log_path = Path(log_path) if log_path else None
        self._log = open(self.log_path, 'wb') if self.log_path else subprocess.DEVNULL
        self.process = subprocess.Popen(self.command, env=env, cwd=cwd, stdin=subprocess.DEVNULL,
                                        stdout=self._log, stderr=subprocess.STDOUT,
                                        start_new_session=True,
                                        preexec_fn=_parent_death_signal(os.getpid()))

    @property
    def pid(self) -> int:
        return self.process.pid

    def poll(self):
        """Return the exit code, or None while it runs."""
        return self.process.poll()

    def output(self) -> str:
        """Return what the process has written to its log so far."""
        if self.log_path is None:
            return ''
        return self.log_path.read_text(errors='replace')

    def wait_for_output(self, text: str, timeout_s: float) -> bool:
        """Wait for ``text`` in the log; False if it did not come in time or the process ended."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if text in self.output():
                return True
            if self.poll() is not None:
                return text in self.output()
            time.sleep(0.05)
        return False

    def wait(self, timeout_s: float):
        """Return the exit code, or None if it still runs after ``timeout_s``."""
        try:
            return self.process.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            return None

    def send_signal(self, signum: int) -> None:
        """Send ``signum`` to the process group, if it still exists."""
        try:
            os.killpg(self.process.pid, signum)
        except ProcessLookupError:
            pass

    def stop(self, timeout_s: float = 10.0, signum: int = signal.SIGINT) -> int:
        """Ask the group to stop with ``signum``, kill it after ``timeout_s``; return the code."""
        if self.process.poll() is None:
            self.send_signal(signum)
            if self.wait(timeout_s) is None:
                self.send_signal(signal.SIGKILL)
                self.process.wait()
        # Children left behind by a process that exited on its own still share the group.
        self.send_signal(signal.SIGKILL)
        if self._log is not subprocess.DEVNULL:
            self._log.close()
        return self.process.returncode

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        self.stop()


def start(package: str, executable: str, arguments=(), env=None, log_path=None,
          cwd=None) -> ManagedProcess:
    """Start an installed executable of ``package`` in a process group of its own."""
    return ManagedProcess([find_executable(package, executable), *arguments], env=env,
                          log_path=log_path, cwd=cwd)
