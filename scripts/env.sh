# Source this file (`. scripts/env.sh`) to use the workspace in a shell: the venv, the colcon
# install space, and ROS traffic kept on this machine's loopback (docs/design.md#discovery).
_ws_root=$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")/.." && pwd)
# shellcheck disable=SC1091
. "$_ws_root/.venv/bin/activate"
# colcon's setup script reads unset variables; relax `set -u` around it.
case $- in *u*) _ws_nounset=1; set +u ;; *) _ws_nounset= ;; esac
# shellcheck disable=SC1091
. "$_ws_root/install/setup.bash"
[ -n "$_ws_nounset" ] && set -u
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
export RMW_IMPLEMENTATION=${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}
export SWARM_WS="$_ws_root"
# No `ros2` command here (docs/design.md#platform): put the executables `ros2 run` would
# exec on PATH,
# so `experiment trial ...` works as `ros2 run experiment_manager experiment trial ...` would.
for _ws_bin in "$_ws_root"/install/*/lib/*/; do
  case ":$PATH:" in *":${_ws_bin%/}:"*) ;; *) PATH="${_ws_bin%/}:$PATH" ;; esac
done
export PATH
unset _ws_bin
unset _ws_root _ws_nounset
