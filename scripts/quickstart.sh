#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: install what is missing, build,
# run the demo and print a summary.
#
#   bash scripts/quickstart.sh
#
# The main job is a mapping run: `omnimapper run configs/odometry_gps_2d.yaml`
# fuses wheel odometry and GPS from the bundled example log (configs/data/,
# generated with known ground truth) on the Ceres backend, prints its summary
# and writes the trajectory (TUM, KITTI) and the graph (g2o, dot, JSON). A
# second step optimises a synthetic pose graph with loop closures. Outputs go
# to out/demo/ in the repository.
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

echo "== 3/3 demo: a mapping run (odometry + GPS), then a pose graph with loop closures"
cd "${repo}"
out_dir="out/demo"
mkdir -p "${out_dir}"
input="${out_dir}/synthetic_2d.g2o"
output="${out_dir}/synthetic_2d_optimized.g2o"

echo "\$ omnimapper run configs/odometry_gps_2d.yaml --output ${out_dir}/mapping"
"${cli}" run configs/odometry_gps_2d.yaml --output "${out_dir}/mapping"

echo "\$ omnimapper generate-graph --output ${input}"
"${cli}" generate-graph --output "${input}"
echo "\$ omnimapper optimize ${input} -o ${output}"
"${cli}" optimize "${input}" -o "${output}"

cat <<EOF

== summary
  mapping outputs  ${repo}/${out_dir}/mapping
  input graph      ${repo}/${input}
  optimised graph  ${repo}/${output}
  program          ${cli} (try: ${cli} --help)
  wall time        $((SECONDS - start)) s (install + build + demo)
Next: bash scripts/test.sh runs the whole test suite.
EOF
