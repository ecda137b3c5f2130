#!/usr/bin/env bash
# The 2D laser SLAM benchmark of docs/benchmarks.md: on the Radish corrected
# Intel and MIT CSAIL logs, with the odometry perturbed (seed 1), the ATE/RPE
# of odometry only, scan matching without loop closure and with it, and the
# wall time on one core (taskset -c 0) as a multiple of the log's duration.
#
#   bash benchmarks/laser2d_benchmark.sh [BUILD_DIR] [DATA_DIR]
#
# BUILD_DIR defaults to build/, DATA_DIR to $OMNIMAPPER_DATA or ../shared/data.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-${repo}/build}"
data="${2:-${OMNIMAPPER_DATA:-${repo}/../shared/data}}"
exe="${build}/apps/omnimapper/omnimapper"
work="$(mktemp -d)"
trap 'rm -rf "${work}"' EXIT
pin=()
command -v taskset >/dev/null && pin=(taskset -c 0)

ape_rpe() {  # GT EST -> "ate_rmse rpe_t_rmse rpe_r_rmse"
  "${exe}" eval --json --order reorder "$1" "$2" 2>/dev/null | python3 -c '
import json, sys
j = json.load(sys.stdin)
print("%.3f %.4f %.2f" % (j["ape"]["rmse"], j["rpe"]["rmse"], j["rpe"]["rot_deg"]["rmse"]))'
}

echo "| log | pipeline | ATE RMSE (m) | RPE trans RMSE (m) | RPE rot RMSE (deg) | loop closures | wall (s) | log duration (s) | x real time |"
echo "|---|---|--:|--:|--:|--:|--:|--:|--:|"
for log in intel csail; do
  ref="${data}/laser2d/radish_corrected/${log}-corrected.log.gz"
  perturbed="${work}/${log}-perturbed.log"
  "${exe}" perturb-odometry "${ref}" -o "${perturbed}" --seed 1 >/dev/null
  read -r ate rpt rpr <<<"$(ape_rpe "${ref}" "${perturbed}")"
  echo "| ${log} | odometry only (perturbed, seed 1) | ${ate} | ${rpt} | ${rpr} | | | | |"
  for loop in false true; do
    cfg="${work}/${log}_${loop}.yaml"
    sed "s/      loop_closure: true/      loop_closure: ${loop}/" "${repo}/configs/laser_2d.yaml" > "${cfg}"
    out="${work}/${log}_${loop}"
    start=$(date +%s.%N)
    "${pin[@]}" "${exe}" run "${cfg}" --dataset "${perturbed}" --output "${out}" > "${out}.txt" 2>&1
    end=$(date +%s.%N)
    wall=$(python3 -c "print('%.1f' % (${end} - ${start}))")
    span=$(grep "dataset time:" "${out}.txt" | sed 's/.*(\(.*\) s).*/\1/')
    loops=$(grep "loop closures:" "${out}.txt" | awk '{print $3}')
    rt=$(python3 -c "print('%.0f' % (${span} / ${wall}))")
    read -r ate rpt rpr <<<"$(ape_rpe "${ref}" "${out}/trajectory.tum")"
    name="scan matching, no loop closure"
    [[ "${loop}" == true ]] && name="scan matching + loop closure"
    echo "| ${log} | ${name} | ${ate} | ${rpt} | ${rpr} | ${loops} | ${wall} | ${span} | ${rt} |"
  done
done

# Issue 13: the raw Radish logs as shipped (bzip2, raw odometry), configs/radish_raw.yaml, one
# core. ACES is scored by the 1279 published relations (Kuemmerle et al. 2009) in their format
# (mean +- std of the absolute and squared errors); Intel and CSAIL by the ATE against their
# corrected logs, associated through benchmarks/radish_reference.py (the corrected logs print
# 6-digit stamps, so their scans are found in the raw log by their readings).
raw="${data}/laser2d/radish_raw"
echo
echo "| raw log | metric | translation (m) | rotation (deg) | max (m) | > 0.5 m | loop closures | CPU (s) | wall (s) | log duration (s) | x real time (wall) |"
echo "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|"
for log in aces intel mit-csail; do
  out="${work}/raw_${log}"
  # One config for the three logs (its loop kernel and loop sigma: docs/benchmarks.md).
  cfg="${repo}/configs/radish_raw.yaml"
  start=$(date +%s.%N)
  /usr/bin/time -f "%U %S" -o "${out}.cpu" "${pin[@]}" "${exe}" run "${cfg}" \
    --dataset "${raw}/${log}.clf.bz2" --output "${out}" > "${out}.txt" 2>&1
  end=$(date +%s.%N)
  wall=$(python3 -c "print('%.1f' % (${end} - ${start}))")
  cpu=$(awk '{printf "%.1f", $1 + $2}' "${out}.cpu")
  span=$(grep "dataset time:" "${out}.txt" | sed 's/.*(\(.*\) s).*/\1/')
  loops=$(grep "loop closures:" "${out}.txt" | awk '{print $3}')
  rt=$(python3 -c "print('%.0f' % (${span} / ${wall}))")
  if [[ "${log}" == aces ]]; then
    "${exe}" eval --json --interpolate "${raw}/aces.relations" "${out}/trajectory.tum" 2>/dev/null |
      python3 -c '
import json, sys
r = json.load(sys.stdin)["relations"]
print("| aces | relations (%d), abs | %.4f ± %.4f | %.3f ± %.3f | %.3f |" % (r["used"], r["mean"], r["std"],
      r["rot_deg"]["mean"], r["rot_deg"]["std"], r["max"]), end="")' | tr -d '\n'
    big=$(python3 - "${raw}/aces.relations" "${out}/trajectory.tum" <<'PY'
import bisect, math, sys
rel = [l.split() for l in open(sys.argv[1]) if l.strip() and not l.startswith("#")]
tr = [list(map(float, l.split())) for l in open(sys.argv[2]) if l.strip() and not l.startswith("#")]
ts = [r[0] for r in tr]
def pose(t):  # linear in x, y, yaw between the neighbours (as eval --interpolate, in 2D)
    i = min(max(bisect.bisect_left(ts, t), 1), len(ts) - 1)
    a, b = tr[i - 1], tr[i]
    u = (t - a[0]) / (b[0] - a[0]) if b[0] > a[0] else 0.0
    ya, yb = 2 * math.atan2(a[6], a[7]), 2 * math.atan2(b[6], b[7])
    d = math.atan2(math.sin(yb - ya), math.cos(yb - ya))
    return a[1] + u * (b[1] - a[1]), a[2] + u * (b[2] - a[2]), ya + u * d
n = 0
for r in rel:
    a, b = pose(float(r[0])), pose(float(r[1]))
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    ex, ey = c * dx + s * dy - float(r[2]), -s * dx + c * dy - float(r[3])
    n += math.hypot(ex, ey) > 0.5
print(n)
PY
)
    echo " ${big} | ${loops} | ${cpu} | ${wall} | ${span} | ${rt} |"
    "${exe}" eval --json --interpolate "${raw}/aces.relations" "${out}/trajectory.tum" 2>/dev/null |
      python3 -c '
import json, sys
r = json.load(sys.stdin)["relations"]
print("| aces | relations, squared | %.4f ± %.4f m² | %.3f ± %.3f deg² | | | | | | | |" % (r["squared"]["mean"],
      r["squared"]["std"], r["rot_deg_squared"]["mean"], r["rot_deg_squared"]["std"]))'
  else
    short="${log%%-*}"; [[ "${short}" == mit ]] && short=csail
    ref="${work}/${short}_reference.tum"
    python3 "${repo}/benchmarks/radish_reference.py" "${raw}/${log}.clf.bz2" \
      "${data}/laser2d/radish_corrected/${short}-corrected.log.gz" "${ref}" >/dev/null
    ate=$("${exe}" eval --json --max-diff 0.02 "${ref}" "${out}/trajectory.tum" 2>/dev/null |
      python3 -c 'import json, sys; print("%.3f" % json.load(sys.stdin)["ape"]["rmse"])')
    echo "| ${short} | ATE RMSE vs corrected | ${ate} | | | | ${loops} | ${cpu} | ${wall} | ${span} | ${rt} |"
  fi
done
