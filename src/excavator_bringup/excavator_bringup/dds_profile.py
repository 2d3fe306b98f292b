"""The Fast DDS profile the project's launchers give the nodes they start, unless one is set.

``config/fastdds_discovery.xml`` (installed in this package's share) makes each participant
announce itself every 0.25 s instead of 3 s, so a node that starts next to running ones is
matched within a fraction of a second (the file says what was measured and what it costs). The
one place naming the variable and the file: ``processes.ros_env()``, ``scripts/env.sh``
(``python -m excavator_bringup.dds_profile``) and ``dig_cycle.launch.py`` all use these. The
nodes never set it: ``ros2 run`` keeps whatever DDS configuration the user has.
"""

import os
import shlex
import sys

from ament_index_python.packages import get_package_share_directory

# Fast DDS 2.14 (Jazzy) reads this one; FASTDDS_DEFAULT_PROFILES_FILE only from Fast DDS 3.
VARIABLE = 'FASTRTPS_DEFAULT_PROFILES_FILE'
FILE_NAME = 'fastdds_discovery.xml'
PACKAGE = 'excavator_bringup'


def profile_path() -> str:
    """Return the installed profile's path (from the ament index)."""
    return os.path.join(get_package_share_directory(PACKAGE), 'config', FILE_NAME)


def with_profile(env: dict) -> dict:
    """Set ``env``'s VARIABLE to the installed profile unless it is set (even empty); return it.

    A value the user set, an empty one included (Fast DDS then loads no profile file), is kept.
    """
    if VARIABLE not in env:
        env[VARIABLE] = profile_path()
    return env


def main(argv=None) -> int:
    """Print the shell line that exports VARIABLE, or nothing when this environment has it.

    Exit 1 (nothing printed) when the profile is not installed (an older build).
    """
    if (argv if argv is not None else sys.argv[1:]):
        print('usage: python -m excavator_bringup.dds_profile\n'
              f'prints "export {VARIABLE}=<installed {FILE_NAME}>" unless {VARIABLE} is set',
              file=sys.stderr)
        return 2
    if VARIABLE in os.environ:
        return 0
    if not os.path.isfile(profile_path()):
        return 1
    print(f'export {VARIABLE}={shlex.quote(profile_path())}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
