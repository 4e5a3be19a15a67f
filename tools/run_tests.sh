#!/usr/bin/env bash
# Second command of the README: set up .venv and run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup_venv.sh
exec .venv/bin/python -m pytest test "$@"
