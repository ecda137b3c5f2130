#!/usr/bin/env bash
# Fuzz every libFuzzer target of tests/fuzz for SECONDS each (default 30).
#
#   bash scripts/fuzz.sh [SECONDS] [TARGET...]      e.g. bash scripts/fuzz.sh 600 carmen
#
# Configures a clang build with OMNIMAPPER_FUZZ=ON in its own folder
# (libFuzzer + ASan + UBSan, no tests, apps, benchmarks or examples), or uses
# one already configured so (scripts/test.sh's ASan + UBSan build), and
# builds only the fuzz_<target> programs and the libraries they link. The
# targets run OMNIMAPPER_FUZZ_JOBS at a time, SECONDS each. Each
# target starts from a corpus made of the committed tests/fuzz/seeds/ and
# tests/fuzz/regressions/ inputs plus head slices of ../shared/data
# (tests/fuzz/make_corpus.py, made at run time, never committed); the
# corpus grows in the build folder across runs. A crash, a timeout (one
# input over 20 s) or an out-of-memory (over 2 GB) is a finding: its input
# is copied to tests/fuzz/regressions/<target>/ (replayed by
# fuzz_regression_test, label unit) and the script exits 1 after all targets.
#
# Environment:
#   OMNIMAPPER_FUZZ_BUILD_DIR  build folder (default: <repo>/build-fuzz)
#   OMNIMAPPER_DATA            the shared datasets (default: <repo>/../shared/data)
#   OMNIMAPPER_JOBS            parallel build jobs (default: nproc)
#   OMNIMAPPER_FUZZ_JOBS       targets fuzzed at once (default: OMNIMAPPER_JOBS)
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${OMNIMAPPER_FUZZ_BUILD_DIR:-${repo}/build-fuzz}"
jobs="${OMNIMAPPER_JOBS:-$(nproc 2>/dev/null || echo 2)}"
fuzz_jobs="${OMNIMAPPER_FUZZ_JOBS:-${jobs}}"
data="${OMNIMAPPER_DATA:-${repo}/../shared/data}"

if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
  awk 'NR > 1 && !/^#/ {exit} NR > 1 {sub(/^# ?/, ""); print}' "${BASH_SOURCE[0]}"
  exit 0
fi
seconds="${1:-30}"
[[ "${seconds}" =~ ^[0-9]+$ && "${seconds}" -gt 0 ]] ||
  { echo "fuzz.sh: SECONDS must be a positive integer, got '${seconds}'" >&2; exit 2; }
shift || true

all_targets=(carmen tum_rgbd pcd_sequence kaist csv_log kitti_velodyne seven_scenes redwood euroc
             g2o_reader graph_file trajectory_file config)
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=("${all_targets[@]}")

command -v clang++ >/dev/null 2>&1 ||
  { echo "fuzz.sh: clang++ not found (scripts/install_deps.sh installs clang)" >&2; exit 1; }
launcher=()
command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)

start=${SECONDS}
# A folder already configured with OMNIMAPPER_FUZZ=ON (scripts/test.sh's
# ASan + UBSan build, which also holds the unit tests) is used as it is.
if grep -q '^OMNIMAPPER_FUZZ:BOOL=ON' "${build_dir}/CMakeCache.txt" 2>/dev/null; then
  echo "[fuzz] build ${build_dir} (configured already)"
else
  echo "[fuzz] configure + build ${build_dir}"
  cmake --log-level=NOTICE -S "${repo}" -B "${build_dir}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -DCMAKE_CXX_COMPILER=clang++ "${launcher[@]}" \
    -DOMNIMAPPER_FUZZ=ON -DOMNIMAPPER_BUILD_TESTS=OFF -DOMNIMAPPER_BUILD_BENCHMARKS=OFF \
    -DOMNIMAPPER_BUILD_APPS=OFF -DOMNIMAPPER_BUILD_EXAMPLES=OFF -DOMNIMAPPER_BUILD_PYTHON=OFF \
    >/dev/null
fi
build_targets=()
for t in "${targets[@]}"; do build_targets+=(--target "fuzz_${t}"); done
cmake --build "${build_dir}" --parallel "${jobs}" "${build_targets[@]}"
echo "[fuzz] built in $((SECONDS - start)) s"

# Per-process scratch folders of the targets (fuzz_folder.h) go to RAM.
scratch_base=/dev/shm
[[ -d "${scratch_base}" && -w "${scratch_base}" ]] || scratch_base="${TMPDIR:-/tmp}"
scratch="$(mktemp -d "${scratch_base}/omnimapper-fuzz.XXXXXX")"
sliced="$(mktemp -d "${TMPDIR:-/tmp}/omnimapper-fuzz-seeds.XXXXXX")"
trap 'rm -rf "${scratch}" "${sliced}"' EXIT
export OMNIMAPPER_FUZZ_DIR="${scratch}"
if [[ -d "${data}" ]]; then
  python3 "${repo}/tests/fuzz/make_corpus.py" --data "${data}" "${sliced}"
else
  echo "[fuzz] warning: ${data} not found; only the committed seeds are used" >&2
fi

# One target: fuzz it for ${seconds} s; a finding's inputs go to
# tests/fuzz/regressions/<target>/. Prints one summary line (or the finding's
# report) and returns 1 on a finding.
fuzz_target() {
  local t="$1"
  local corpus="${build_dir}/corpus/${t}"
  local artifacts="${build_dir}/artifacts/${t}"
  local log="${build_dir}/fuzz_${t}.log"
  mkdir -p "${corpus}" "${artifacts}"
  local src
  for src in "${repo}/tests/fuzz/seeds/${t}" "${repo}/tests/fuzz/regressions/${t}" "${sliced}/${t}"; do
    [[ -d "${src}" ]] && find "${src}" -maxdepth 1 -type f -exec cp -f {} "${corpus}/" \;
  done
  rm -f "${artifacts}"/*
  local rc=0
  "${build_dir}/tests/fuzz/fuzz_${t}" "${corpus}" -max_total_time="${seconds}" -timeout=20 \
    -rss_limit_mb=2048 -max_len=65536 -artifact_prefix="${artifacts}/" -print_final_stats=1 \
    >"${log}" 2>&1 || rc=$?
  local runs cov
  runs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "${log}" | grep -o '[0-9]*$' || true)"
  cov="$(grep -o 'cov: [0-9]*' "${log}" | tail -1 || true)"
  local found=("${artifacts}"/*)
  if [[ ${rc} -ne 0 || -e "${found[0]}" ]]; then
    mkdir -p "${repo}/tests/fuzz/regressions/${t}"
    local f
    for f in "${found[@]}"; do [[ -e "${f}" ]] && cp -f "${f}" "${repo}/tests/fuzz/regressions/${t}/"; done
    { echo "[fuzz] ${t}: FINDING (exit ${rc}), input(s) copied to tests/fuzz/regressions/${t}/; log ${log}:"
      grep -m 12 -E 'ERROR|SUMMARY|runtime error|==[0-9]+==|#[0-9]+ 0x' "${log}" | sed 's/^/    /' || true
    } >"${log}.summary"
    return 1
  fi
  echo "[fuzz] ${t}: no crash in ${seconds} s (${runs:-?} runs, ${cov:-cov ?})" >"${log}.summary"
}

# The targets run ${fuzz_jobs} at a time (each fuzzer is one process on one
# core); their summaries are printed in the targets' order.
findings=0
running=0
for t in "${targets[@]}"; do
  if [[ ${running} -ge ${fuzz_jobs} ]]; then
    wait -n || findings=$((findings + 1))
    running=$((running - 1))
  fi
  fuzz_target "${t}" &
  running=$((running + 1))
done
while [[ ${running} -gt 0 ]]; do
  wait -n || findings=$((findings + 1))
  running=$((running - 1))
done
for t in "${targets[@]}"; do cat "${build_dir}/fuzz_${t}.log.summary"; done

echo "[fuzz] ${#targets[@]} target(s), ${findings} with findings, $((SECONDS - start)) s in all"
[[ ${findings} -eq 0 ]]
