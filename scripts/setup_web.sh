#!/usr/bin/env bash
# Installs and builds the ground station's page: `npm ci` against the committed lock file,
# then `npm run build` (copies the libraries' dist files into ground_station/www/vendor/).
# Runs only when node_modules is missing or older than package-lock.json (or vendor/ is
# missing); silent when up to date; any failure stops with npm's own message and exit code.
# Called by scripts/setup.sh; can be run by hand.
set -euo pipefail

www="$(cd "$(dirname "$0")/.." && pwd)/ground_station/www"
[ -f "$www/package-lock.json" ] || { echo "setup_web: $www/package-lock.json missing" >&2; exit 1; }
command -v npm >/dev/null 2>&1 || { echo "setup_web: npm not found (scripts/setup.sh installs it)" >&2; exit 1; }

stamp="$www/node_modules/.package-lock.json"  # written by npm at every install
if [ -f "$stamp" ] && [ ! "$www/package-lock.json" -nt "$stamp" ] && [ -f "$www/vendor/uPlot.esm.js" ]; then
  exit 0
fi

echo "setup_web: npm ci + build in ground_station/www"
log=$(mktemp)
trap 'rm -f "$log"' EXIT
cd "$www"
if ! npm ci --no-audit --no-fund --loglevel=error >"$log" 2>&1; then
  cat "$log" >&2
  echo "setup_web: npm ci failed" >&2
  exit 1
fi
if ! npm run build --silent >"$log" 2>&1; then
  cat "$log" >&2
  echo "setup_web: npm run build failed" >&2
  exit 1
fi
