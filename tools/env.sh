# Source me: the environment every project command runs in (venv + colcon install space).
# shellcheck shell=bash
_exo_root=$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")/.." && pwd)
# shellcheck disable=SC1091
. "$_exo_root/.venv/bin/activate"
export AMENT_PREFIX_PATH="$_exo_root/.venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export CMAKE_PREFIX_PATH="$_exo_root/.venv${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
if [ -f "$_exo_root/install/setup.sh" ]; then
  # colcon's setup.sh is not nounset-safe
  _exo_u=$(set +o | grep nounset); set +u
  COLCON_CURRENT_PREFIX="$_exo_root/install" . "$_exo_root/install/setup.sh"
  eval "$_exo_u"
fi
# Stay on this machine; the orchestrator and tests also pick a domain id of their own.
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
unset _exo_root _exo_u
