#!/usr/bin/env bash
# Install the Debian 12 packages OmniMapper needs, and only those that are missing.
#
#   bash scripts/install_deps.sh            install what is missing
#   bash scripts/install_deps.sh --check    only report; exit 1 if something is missing
#
# The package list lives in scripts/debian-packages.txt (one per line, '#' comments).
# Idempotent: when everything is installed it touches nothing, not even `apt-get update`.
# Runs as root; otherwise uses sudo when it is available.
set -euo pipefail

script_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
list_file="${OMNIMAPPER_PACKAGE_LIST:-${script_dir}/debian-packages.txt}"
check_only=0

for arg in "$@"; do
  case "${arg}" in
    --check) check_only=1 ;;
    -h|--help) awk 'NR > 1 && !/^#/ {exit} NR > 1 {sub(/^# ?/, ""); print}' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "install_deps: unknown argument '${arg}' (try --help)" >&2; exit 2 ;;
  esac
done

log() { echo "[install_deps] $*"; }

if [[ ! -r "${list_file}" ]]; then
  echo "install_deps: cannot read the package list ${list_file}" >&2
  exit 2
fi
if ! command -v dpkg-query >/dev/null 2>&1; then
  echo "install_deps: dpkg-query not found; this script supports Debian 12 (and derivatives) only" >&2
  exit 2
fi

# Strip comments and whitespace; one package name per line.
mapfile -t packages < <(sed -e 's/#.*//' -e 's/[[:space:]]//g' "${list_file}" | grep -v '^$')

missing=()
for pkg in "${packages[@]}"; do
  status="$(dpkg-query -W -f='${db:Status-Status}' "${pkg}" 2>/dev/null || true)"
  if [[ "${status}" != "installed" ]]; then
    missing+=("${pkg}")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  log "all ${#packages[@]} packages from $(basename "${list_file}") are installed; nothing to do"
  exit 0
fi

log "${#packages[@]} packages listed, ${#missing[@]} missing: ${missing[*]}"
if [[ ${check_only} -eq 1 ]]; then
  exit 1
fi

if [[ ${EUID} -eq 0 ]]; then
  as_root=()
elif command -v sudo >/dev/null 2>&1; then
  as_root=(sudo)
  log "not root; using sudo"
else
  echo "install_deps: need root to install packages and sudo is not available." >&2
  echo "install_deps: as root, run: apt-get install --no-install-recommends ${missing[*]}" >&2
  exit 1
fi

export DEBIAN_FRONTEND=noninteractive
log "running apt-get update"
"${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q
log "running apt-get install --no-install-recommends ${missing[*]}"
start=${SECONDS}
"${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q \
  --no-install-recommends "${missing[@]}"
log "installed ${#missing[@]} package(s) in $((SECONDS - start)) s"
