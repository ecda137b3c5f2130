#!/usr/bin/env bash
# Start-up and whole-process time of the omnimapper program (docs/benchmarks.md,
# "Start-up"): for each command, RUNS runs after two warm-ups, the median
# (min-max) wall time, and the number of shared objects the dynamic loader
# mapped (LD_DEBUG=files), plus the load average before and after.
#
#   bash benchmarks/startup_benchmark.sh [OMNIMAPPER_EXE] [RUNS]
#
# OMNIMAPPER_EXE defaults to build/apps/omnimapper/omnimapper, RUNS to 11.
# OMNIMAPPER_DATA (default <repo>/../shared/data) holds posegraph/intel.g2o and
# laser2d/intel (the 2D laser run of configs/laser_2d.yaml).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
exe="${1:-${repo}/build/apps/omnimapper/omnimapper}"
runs="${2:-11}"
data="${OMNIMAPPER_DATA:-${repo}/../shared/data}"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/omnimapper-startup.XXXXXX")"
trap 'rm -rf "${tmp}"' EXIT

# median (min-max) of the wall times, in ms, of `"$@"` run RUNS times.
timed() {
  local times=()
  "$@" >/dev/null 2>&1 || { echo "failed: $*" >&2; exit 1; }
  "$@" >/dev/null 2>&1
  for _ in $(seq "${runs}"); do
    local t0 t1
    t0=$(date +%s%N)
    "$@" >/dev/null 2>&1
    t1=$(date +%s%N)
    times+=($(((t1 - t0) / 1000000)))
  done
  printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {printf "%d ms (%d-%d)", a[int((NR+1)/2)], a[1], a[NR]}'
}

libraries() {
  LD_DEBUG=files "$@" 2>&1 >/dev/null | grep -c 'generating link map' || true
}

# How many of the mapped objects are PCL, OpenCV, Open3D or VTK libraries.
heavy() {
  LD_DEBUG=files "$@" 2>&1 >/dev/null | grep 'generating link map' |
    grep -cE 'lib(pcl_|opencv_|Open3D|vtk)' || true
}

graph="${data}/posegraph/intel.g2o"
laser="${data}/laser2d"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "| command | wall median (min-max), ${runs} runs | shared objects mapped | of them PCL / OpenCV / Open3D / VTK |"
echo "|---|--:|--:|---|"
row() {
  local label="$1"
  shift
  echo "| ${label} | $(timed "$@") | $(libraries "$@") | $(heavy "$@") |"
}
row '`omnimapper --version`' "${exe}" --version
row '`omnimapper -v --version`' "${exe}" -v --version
row '`omnimapper optimize intel.g2o`' "${exe}" optimize "${graph}" -o "${tmp}/intel_opt.g2o"
row '`omnimapper eval intel.g2o intel_opt.g2o`' "${exe}" eval "${graph}" "${tmp}/intel_opt.g2o"
log="${laser}/radish_corrected/intel-corrected.log.gz"
if [[ -f "${log}" ]]; then
  row '`omnimapper run configs/laser_2d.yaml --start 0 --end 60` (the first 26 s of intel)' "${exe}" run \
    "${repo}/configs/laser_2d.yaml" --dataset "${log}" --start 0 --end 60 --output "${tmp}/laser" --quiet
fi
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
