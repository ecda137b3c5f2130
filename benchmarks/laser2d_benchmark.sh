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
