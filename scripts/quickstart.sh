#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: install what is missing, build,
# run the demo and print a summary.
#
#   bash scripts/quickstart.sh
#
# Until the mapper and the simulator exist, the demo is pose-graph optimisation:
# `omnimapper generate-graph` writes a noisy synthetic 2D pose graph with loop
# closures (known seed, known ground truth) and `omnimapper optimize` solves it
# on the Ceres backend. Outputs go to out/demo/ in the repository.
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

echo "== 3/3 demo: optimise a synthetic 2D pose graph"
cd "${repo}"
out_dir="out/demo"
mkdir -p "${out_dir}"
input="${out_dir}/synthetic_2d.g2o"
output="${out_dir}/synthetic_2d_optimized.g2o"

echo "\$ omnimapper generate-graph --output ${input}"
"${cli}" generate-graph --output "${input}"
echo "\$ omnimapper optimize ${input} -o ${output}"
"${cli}" optimize "${input}" -o "${output}"

cat <<EOF

== summary
  input graph      ${repo}/${input}
  optimised graph  ${repo}/${output}
  program          ${cli} (try: ${cli} --help)
  wall time        $((SECONDS - start)) s (install + build + demo)
Next: bash scripts/test.sh runs the whole test suite.
EOF
