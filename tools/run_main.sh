#!/usr/bin/env bash
# First command of the README: set up .venv and run the main job, a complete SIL run of the
# paper's scenario (Case 1 with dead-zone, 20 s, simulated-time lockstep); results in
# results/sil/case1_deadzone/. Arguments go to `sil` (e.g. --processes, --duration 5).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup_venv.sh
exec .venv/bin/sil config/case1_deadzone.yaml "$@"
