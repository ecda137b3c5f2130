#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: install what is missing, build,
# run the demo and print a summary.
#
#   bash scripts/quickstart.sh
#
# The main job is 2D laser SLAM on generated data: `omnimapper simulate` drives
# a robot around an office loop and writes a CARMEN log (laser + drifting
# wheel odometry) with its exact ground truth; `omnimapper run
# configs/sim_laser_2d.yaml` maps it (odometry + point-to-line scan matching +
# loop closure on the Ceres backend), prints its summary and writes the
# trajectory, the graph and an occupancy grid (map.pgm/png/yaml); `omnimapper
# eval` then scores the trajectory against the ground truth, beside the
# odometry's own error. Outputs go to out/demo/ in the repository.
# Environment: OMNIMAPPER_BUILD_DIR, OMNIMAPPER_BUILD_TYPE, OMNIMAPPER_JOBS (see build.sh).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${OMNIMAPPER_BUILD_DIR:-${repo}/build}"
[[ "${build_dir}" == /* ]] || build_dir="${PWD}/${build_dir}"
export OMNIMAPPER_BUILD_DIR="${build_dir}"  # build.sh builds exactly here
start=${SECONDS}

case "${1:-}" in
  "") ;;
  -h|--help) awk 'NR > 1 && !/^#/ {exit} NR > 1 {sub(/^# ?/, ""); print}' "${BASH_SOURCE[0]}"; exit 0 ;;
  *) echo "quickstart.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
esac

echo "== 1/3 dependencies"
bash "${repo}/scripts/install_deps.sh"

echo "== 2/3 build (the omnimapper program)"
bash "${repo}/scripts/build.sh" --quiet --target omnimapper

cli="${build_dir}/apps/omnimapper/omnimapper"
if [[ ! -x "${cli}" ]]; then
  echo "quickstart: the build did not produce ${cli}" >&2
  exit 1
fi

echo "== 3/3 demo: 2D laser SLAM on a simulated office loop, evaluated against its ground truth"
cd "${repo}"
out_dir="out/demo"
mkdir -p "${out_dir}"
sim="${out_dir}/sim"
map="${out_dir}/laser_2d"

echo "\$ omnimapper simulate --world office --sensors laser2d,odometry --seed 1 -o ${sim}"
"${cli}" simulate --world office --sensors laser2d,odometry --seed 1 -o "${sim}"
echo "\$ omnimapper run configs/sim_laser_2d.yaml --dataset ${sim}/carmen/sim.log --output ${map}"
"${cli}" run configs/sim_laser_2d.yaml --dataset "${sim}/carmen/sim.log" --output "${map}"
echo "\$ omnimapper eval ${sim}/carmen/ground_truth.tum ${map}/trajectory.tum   # laser SLAM"
"${cli}" eval "${sim}/carmen/ground_truth.tum" "${map}/trajectory.tum"
echo "\$ omnimapper eval ${sim}/carmen/ground_truth.tum ${sim}/carmen/sim.log   # odometry alone"
"${cli}" eval "${sim}/carmen/ground_truth.tum" "${sim}/carmen/sim.log"

cat <<EOF

== summary
  simulated data   ${repo}/${sim}
  mapping outputs  ${repo}/${map} (trajectory.tum, graph.g2o, map.pgm/png/yaml)
  program          ${cli} (try: ${cli} --help)
  wall time        $((SECONDS - start)) s (install + build + demo)
Next: bash scripts/test.sh runs the whole test suite.
EOF
