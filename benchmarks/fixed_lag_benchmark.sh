#!/usr/bin/env bash
# Long fixed-lag runs (docs/benchmarks.md, "Long fixed-lag runs"): wheel
# encoders + GPS on the simulated campus with configs/sim_kaist_2d_fixed_lag.yaml
# (backend.mode fixed_lag, lag 50, window 10, a pose every 0.2 s, so
# mapper.history resolves to bounded), for several run lengths. Prints, per
# length, the poses, the whole process's wall and user CPU time on one core
# (taskset -c 0), the CPU time per pose and its ratio to the first length's,
# the peak RSS and the ATE. Constant cost per pose means a ratio near 1.
#
#   bash benchmarks/fixed_lag_benchmark.sh [BUILD_DIR] [DURATION_S...]
#
# BUILD_DIR defaults to build/; durations default to 200 2000 20000 s (1k, 10k,
# 100k poses). The simulated sets are written under $OMNIMAPPER_BENCH_DIR
# (default: a temporary folder) and reused when they exist there; 20000 s is
# about 0.8 GB and takes about 4 minutes to simulate.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-${repo}/build}"
shift || true
durations=("$@")
[[ ${#durations[@]} -gt 0 ]] || durations=(200 2000 20000)
exe="${build}/apps/omnimapper/omnimapper"
[[ -x "${exe}" ]] || { echo "fixed_lag_benchmark: ${exe} not found (build first)" >&2; exit 1; }
work="${OMNIMAPPER_BENCH_DIR:-}"
if [[ -z "${work}" ]]; then
  work="$(mktemp -d)"
  trap 'rm -rf "${work}"' EXIT
fi
pin=()
command -v taskset >/dev/null && pin=(taskset -c 0)

echo "| simulated s | poses | wall s | user CPU s | CPU ms / pose | ratio to first | peak RSS MB | ATE m |"
echo "|--:|--:|--:|--:|--:|--:|--:|--:|"
first=""
for d in "${durations[@]}"; do
  sim="${work}/campus_${d}"
  if [[ ! -d "${sim}/kaist" ]]; then
    "${exe}" simulate --world campus --sensors odometry,gps --duration "${d}" --seed 1 \
      -o "${sim}" >/dev/null
  fi
  out="${work}/out_${d}"
  log="${work}/run_${d}.txt"
  "${pin[@]}" /usr/bin/time -f "TIME %e %U %M" "${exe}" run \
    "${repo}/configs/sim_kaist_2d_fixed_lag.yaml" --dataset "${sim}/kaist" --output "${out}" -q \
    >"${log}" 2>&1 || { cat "${log}" >&2; exit 1; }
  python3 - "${log}" "${d}" "${first}" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
d, first = sys.argv[2], sys.argv[3]
wall, user, rss_kb = re.search(r"TIME ([\d.]+) ([\d.]+) (\d+)", text).groups()
poses = int(re.search(r"poses:\s+(\d+)", text).group(1))
ate = re.search(r"ATE ([\d.]+) m", text)
per_pose = 1e3 * float(user) / poses
ratio = per_pose / float(first) if first else 1.0
print(f"| {d} | {poses} | {float(wall):.1f} | {float(user):.1f} | {per_pose:.3f} | {ratio:.2f} | "
      f"{int(rss_kb) / 1024:.0f} | {ate.group(1) if ate else '-'} |")
open(sys.argv[1] + ".per_pose", "w").write(f"{per_pose}")
PY
  [[ -n "${first}" ]] || first="$(cat "${log}.per_pose")"
done
