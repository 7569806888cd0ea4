# Source from the repository root (after `make setup`): venv active + catkin workspace sourced.
#   bash -c 'source scripts/env.sh && rostest safety_pipeline message_validator.test'
_sp_repo="$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")/.." && pwd)"
_sp_ws="${SP_WS:-$_sp_repo/.ws}"
if [ ! -f "$_sp_ws/devel/setup.bash" ] || [ ! -x "$_sp_repo/.venv/bin/python" ]; then
  echo "safety_pipeline: not set up yet; run 'make setup' in $_sp_repo first" >&2
  unset _sp_repo _sp_ws
  return 1 2>/dev/null || exit 1
fi
# shellcheck disable=SC1091
source "$_sp_repo/.venv/bin/activate"
# shellcheck disable=SC1091
source "$_sp_ws/devel/setup.bash"
export ROS_PYTHON_VERSION=3
unset _sp_repo _sp_ws
