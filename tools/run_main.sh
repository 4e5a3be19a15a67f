#!/usr/bin/env bash
# First command of the README: set up .venv and run the main job, the offline study.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup_venv.sh
exec .venv/bin/study --out results/study "$@"
