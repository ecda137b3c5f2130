#!/usr/bin/env bash
# The whole test suite, from a fresh Debian 12 machine: install what is missing,
# build, run every ctest label (unit, dataset, slow), then install OmniMapper
# into a temporary prefix and build and run examples/consumer and
# examples/custom_plugin against that installed copy (checks the exported
# find_package(omnimapper) package).
#
#   bash scripts/test.sh [CTEST_ARGS...]      e.g. bash scripts/test.sh -L unit
#
# Environment:
#   OMNIMAPPER_DATA          the shared datasets (default: <repo>/../shared/data)
#   OMNIMAPPER_TEST_TIMEOUT  per-test timeout in seconds (default: 900)
#   OMNIMAPPER_BUILD_DIR, OMNIMAPPER_BUILD_TYPE, OMNIMAPPER_JOBS (see build.sh)
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${OMNIMAPPER_BUILD_DIR:-${repo}/build}"
build_type="${OMNIMAPPER_BUILD_TYPE:-Release}"
jobs="${OMNIMAPPER_JOBS:-$(nproc 2>/dev/null || echo 2)}"
timeout="${OMNIMAPPER_TEST_TIMEOUT:-900}"
start=${SECONDS}

if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
  awk 'NR > 1 && !/^#/ {exit} NR > 1 {sub(/^# ?/, ""); print}' "${BASH_SOURCE[0]}"
  exit 0
fi

echo "== 1/4 dependencies"
bash "${repo}/scripts/install_deps.sh"

echo "== 2/4 build"
bash "${repo}/scripts/build.sh"

echo "== 3/4 tests"
data="${OMNIMAPPER_DATA:-${repo}/../shared/data}"
if [[ -d "${data}" ]]; then
  data="$(cd "${data}" && pwd)"
else
  echo "[test] warning: data folder ${data} not found; dataset tests will fail or skip" >&2
fi
export OMNIMAPPER_DATA="${data}"
echo "[test] OMNIMAPPER_DATA=${OMNIMAPPER_DATA}"
tests_start=${SECONDS}
ctest --test-dir "${build_dir}" --output-on-failure --no-tests=error \
  --parallel "${jobs}" --timeout "${timeout}" "$@"
echo "[test] ctest done in $((SECONDS - tests_start)) s"

echo "== 4/4 installed package: the examples against a temporary prefix"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/omnimapper-install.XXXXXX")"
trap 'rm -rf "${tmp}"' EXIT
cmake --install "${build_dir}" --prefix "${tmp}/prefix" >"${tmp}/install.log" ||
  { cat "${tmp}/install.log"; exit 1; }
echo "[test] installed into ${tmp}/prefix ($(grep -c 'Installing\|Up-to-date' "${tmp}/install.log") files)"
if [[ -x "${tmp}/prefix/bin/omnimapper" ]]; then
  "${tmp}/prefix/bin/omnimapper" --version
fi

launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
# Each example is a standalone CMake project: configure it against the prefix only.
build_example() {
  local name="$1"
  cmake -S "${repo}/examples/${name}" -B "${tmp}/${name}-build" -DCMAKE_BUILD_TYPE="${build_type}" \
    -DCMAKE_PREFIX_PATH="${tmp}/prefix" "${launcher[@]}"
  cmake --build "${tmp}/${name}-build" --parallel "${jobs}"
}
build_example consumer
"${tmp}/consumer-build/omnimapper_consumer"
if [[ -f "${repo}/examples/custom_plugin/CMakeLists.txt" ]]; then
  build_example custom_plugin
  "${tmp}/custom_plugin-build/omnimapper_custom_plugin" \
    "${repo}/examples/custom_plugin/compass_2d.yaml" --output "${tmp}/custom_plugin-out"
fi

echo "[test] all passed in $((SECONDS - start)) s"
