#!/usr/bin/env bash
# The whole test suite, from a fresh Debian 12 machine: install what is missing,
# build, run every ctest label (unit, dataset, slow), then install OmniMapper
# into a temporary prefix and build and run examples/consumer and
# examples/custom_plugin against that installed copy (checks the exported
# find_package(omnimapper) package). Then, when asked for (off by default
# until a whole run of them is green), the sanitizer and fuzz jobs
# (README "Sanitizers and fuzzing in CI"), each building only what it runs:
#   5. the unit label under ASan + UBSan (build-asan/: clang, which also
#      builds the fuzz programs),
#   6. the threaded tests under TSan (build-tsan/, only those executables),
#   7. scripts/fuzz.sh: every fuzz target for 30 s (in build-asan/).
#
#   bash scripts/test.sh [CTEST_ARGS...]      e.g. bash scripts/test.sh -L unit
#
# Environment:
#   OMNIMAPPER_DATA          the shared datasets (default: <repo>/../shared/data)
#   OMNIMAPPER_TEST_TIMEOUT  per-test timeout in seconds (default: 900)
#   OMNIMAPPER_BUILD_DIR, OMNIMAPPER_BUILD_TYPE, OMNIMAPPER_JOBS (see build.sh)
#   OMNIMAPPER_SANITIZERS    1 runs steps 5 and 6 (default: 0 until a whole run is green;
#                            README "Sanitizers and fuzzing in CI")
#   OMNIMAPPER_FUZZ_SECONDS  seconds per fuzz target in step 7; 0 skips it (default: 0;
#                            30 is the CI setting once steps 5-7 are on)
#   OMNIMAPPER_SOAK_POSES    poses of the long run in tests/mapper/fixed_lag_soak_test.cpp
#                            (label slow; default 20000)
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

echo "== 1/7 dependencies"
bash "${repo}/scripts/install_deps.sh"

echo "== 2/7 build"
bash "${repo}/scripts/build.sh"

echo "== 3/7 tests"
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

echo "== 4/7 installed package: the examples against a temporary prefix"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/omnimapper-install.XXXXXX")"
trap 'rm -rf "${tmp}"' EXIT
cmake --install "${build_dir}" --prefix "${tmp}/prefix" >"${tmp}/install.log" ||
  { cat "${tmp}/install.log"; exit 1; }
echo "[test] installed into ${tmp}/prefix ($(grep -c 'Installing\|Up-to-date' "${tmp}/install.log") files)"
if [[ -x "${tmp}/prefix/bin/omnimapper" ]]; then
  "${tmp}/prefix/bin/omnimapper" --version
  # --version is the launcher's own answer; a command loads the installed
  # module (lib/omnimapper/libomnimapper_cli.so); describing a PCL plugin
  # loads the installed plugin module through the installed manifest.
  "${tmp}/prefix/bin/omnimapper" plugins >/dev/null
  "${tmp}/prefix/bin/omnimapper" plugins --describe pcd_sequence >/dev/null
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
  # The same plugin as a module, loaded by the installed stock program.
  "${tmp}/prefix/bin/omnimapper" run "${tmp}/custom_plugin-build/compass_2d_module.yaml" \
    --output "${tmp}/custom_plugin-module-out"
fi

# Sanitizer builds: -O1 with line tables only (quick to compile, still fast
# enough to run the tests, stack traces with file:line), no benchmarks,
# examples or Python module, and only the targets the step runs.
sanitizer_configure() {
  local dir="$1"
  shift
  cmake --log-level=NOTICE -S "${repo}" -B "${dir}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1" -DOMNIMAPPER_BUILD_BENCHMARKS=OFF \
    -DOMNIMAPPER_BUILD_EXAMPLES=OFF -DOMNIMAPPER_BUILD_PYTHON=OFF "${launcher[@]}" "$@" >/dev/null
}
asan_dir="${repo}/build-asan"
fuzz_seconds="${OMNIMAPPER_FUZZ_SECONDS:-0}"
if [[ "${OMNIMAPPER_SANITIZERS:-0}" == "1" ]]; then
  echo "== 5/7 ASan + UBSan: the unit label (clang; the same build holds the fuzz programs)"
  step=${SECONDS}
  # OMNIMAPPER_FUZZ=ON is ASan + UBSan + libFuzzer's coverage instrumentation:
  # one clang build serves this step and step 7 (CMakeLists.txt says why).
  # The Python module is left out: the interpreter is not instrumented, so
  # the ASan runtime would have to be preloaded into it.
  sanitizer_configure "${asan_dir}" -DCMAKE_CXX_COMPILER=clang++ -DOMNIMAPPER_FUZZ=ON
  asan_targets=(--target omnimapper_tests_unit)
  [[ "${fuzz_seconds}" != "0" ]] && asan_targets+=(--target fuzz_all)
  cmake --build "${asan_dir}" --parallel "${jobs}" "${asan_targets[@]}"
  echo "[test] ASan build done in $((SECONDS - step)) s"
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1" \
    UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1" \
    ctest --test-dir "${asan_dir}" --output-on-failure --no-tests=error --parallel "${jobs}" \
    --timeout "${timeout}" -L unit
  echo "[test] ASan + UBSan step done in $((SECONDS - step)) s"

  echo "== 6/7 TSan: the threaded tests"
  step=${SECONDS}
  tsan_dir="${repo}/build-tsan"
  # The tests that start threads: the mapper stress test (8 threads on one
  # Mapper), the playback and system clocks (waiters woken from another
  # thread) and the scan matcher's loop-closure worker (the one case that
  # runs it). The scan matcher's other cases are single-threaded and slow
  # under TSan; they run in step 5.
  tsan_tests=(mapper_stress_test clock_test scan_matcher_2d_test)
  tsan_filter='^(MapperStressTest\..*|PlaybackClockTest\..*|SystemClockTest\..*|ScanMatcher2dPluginTest\.LoopClosureCorrectsTheDrift)$'
  sanitizer_configure "${tsan_dir}" -DOMNIMAPPER_TSAN=ON
  tsan_targets=()
  for t in "${tsan_tests[@]}"; do tsan_targets+=(--target "${t}"); done
  cmake --build "${tsan_dir}" --parallel "${jobs}" "${tsan_targets[@]}"
  echo "[test] TSan build done in $((SECONDS - step)) s"
  TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1" \
    ctest --test-dir "${tsan_dir}" --output-on-failure --no-tests=error --parallel "${jobs}" \
    --timeout "${timeout}" -R "${tsan_filter}"
  echo "[test] TSan step done in $((SECONDS - step)) s"
fi

if [[ "${fuzz_seconds}" != "0" ]]; then
  echo "== 7/7 fuzzing: every target for ${fuzz_seconds} s"
  # Reuses step 5's build when it ran (the fuzz programs are built there).
  if [[ "${OMNIMAPPER_SANITIZERS:-0}" == "1" ]]; then
    OMNIMAPPER_FUZZ_BUILD_DIR="${OMNIMAPPER_FUZZ_BUILD_DIR:-${asan_dir}}" \
      bash "${repo}/scripts/fuzz.sh" "${fuzz_seconds}"
  else
    bash "${repo}/scripts/fuzz.sh" "${fuzz_seconds}"
  fi
fi

echo "[test] all passed in $((SECONDS - start)) s"
