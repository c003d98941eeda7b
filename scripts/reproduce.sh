#!/usr/bin/env bash
# One command: install dependencies, build, and reproduce the study (runs, figures, report).
# Usage: scripts/reproduce.sh [granshear reproduce options], e.g. --quick or --out DIR
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
./build/apps/granshear reproduce --out results/reproduction "$@"
