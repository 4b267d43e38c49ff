#!/usr/bin/env bash
# Regenerates docs/measurements.md whole: every measurement's records under docs/data/ (renders, their
# stats and compare JSON, the tools' results and plots), then the page from those records alone
# (tools/measurements.py: each measurement's commands and table). Several hours on lavapipe (2 cores),
# most of it the sweeps' references; run after the build (README command 1). Give measurement names
# (tools/measurements.py list) to run only those; the page is always written whole.
set -euo pipefail
cd "$(dirname "$0")/.."
/usr/bin/python3 tools/measurements.py run --binary build/manylight "$@"
/usr/bin/python3 tools/measurements.py page
