#!/usr/bin/env bash
# Configure and build OmniMapper.
#
#   bash scripts/build.sh [--quiet] [--target NAME]... [-DVAR=VALUE]...
#
# Builds into build/ beside the sources (Release, all cores, ccache when it is
# installed). -D options go to the CMake configure step, --target limits the
# build, --quiet hides CMake's configure-time status messages (warnings and
# errors still show). Environment overrides:
#   OMNIMAPPER_BUILD_DIR   build folder (default: <repo>/build)
#   OMNIMAPPER_BUILD_TYPE  CMake build type (default: Release)
#   OMNIMAPPER_JOBS        parallel jobs (default: nproc)
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${OMNIMAPPER_BUILD_DIR:-${repo}/build}"
build_type="${OMNIMAPPER_BUILD_TYPE:-Release}"
jobs="${OMNIMAPPER_JOBS:-$(nproc 2>/dev/null || echo 2)}"

configure_args=()
targets=()
log_level=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --target) [[ $# -ge 2 ]] || { echo "build.sh: --target needs a name" >&2; exit 2; }
              targets+=(--target "$2"); shift 2 ;;
    -D*) configure_args+=("$1"); shift ;;
    --quiet) log_level=(--log-level=NOTICE); shift ;;
    -h|--help) awk 'NR > 1 && !/^#/ {exit} NR > 1 {sub(/^# ?/, ""); print}' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "build.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
  esac
done

if command -v ccache >/dev/null 2>&1; then
  configure_args+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  launcher="ccache"
else
  launcher="none (ccache not installed)"
fi

echo "[build] ${repo} -> ${build_dir} (${build_type}, ${jobs} jobs, compiler launcher: ${launcher})"
start=${SECONDS}
cmake "${log_level[@]}" -S "${repo}" -B "${build_dir}" -DCMAKE_BUILD_TYPE="${build_type}" \
  "${configure_args[@]}"
cmake --build "${build_dir}" --parallel "${jobs}" "${targets[@]}"
echo "[build] done in $((SECONDS - start)) s"
