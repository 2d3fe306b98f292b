# Source this file: the project's virtual environment, the built workspace, and DDS kept on this
# machine (with the project's Fast DDS profile unless one is set). ROS_DOMAIN_ID is kept if set,
# else drawn per shell so parallel runs never cross.
_nounset="$(set -o | grep -q "nounset *on" && echo 1 || true)"
set +u  # colcon's setup scripts read unset variables
_repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
. "$_repo/.venv/bin/activate"
export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export CMAKE_PREFIX_PATH="$VIRTUAL_ENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
if [ -f "$_repo/ros_ws/install/setup.bash" ]; then
  # shellcheck disable=SC1091
  . "$_repo/ros_ws/install/setup.bash"
fi
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
# The project's Fast DDS profile (discovery announced every 0.25 s), found through the ament
# index, unless a profile is set already; excavator_bringup.dds_profile names the variable.
if _profile="$(python -m excavator_bringup.dds_profile 2>/dev/null)"; then
  eval "$_profile"
fi
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( ($$ % 100) + 1 ))}"
export PYTHONUNBUFFERED=1
[ -n "$_nounset" ] && set -u
unset _repo _nounset _profile
