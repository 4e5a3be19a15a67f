#!/usr/bin/env bash
# First command of the README: set up .venv and run the main job, a complete SIL run of the
# paper's scenario (Case 1 with dead-zone, 20 s, simulated-time lockstep), recorded. The run
# folder results/sil/case1_deadzone/ gets the bag, the figure, metrics.json and report.md
# (a bag of an earlier main job there is replaced). Arguments go to `sil` (e.g. --duration 5).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup_venv.sh
rm -rf results/sil/case1_deadzone/bag
exec .venv/bin/sil config/case1_deadzone.yaml --record "$@"
