#!/usr/bin/env bash
# The matplotlib scripts in plots/ on tiny fixtures (issue 12 item 7): plots_test.py CASE.
# Exit 77 (ctest: skipped) when /usr/bin/python3 or its matplotlib is missing (the commands
# run the scripts with /usr/bin/python3; scripts/setup.sh installs python3-matplotlib).
# Usage: check_plots.sh SOURCE_DIR CASE
set -euo pipefail
if ! [[ -x /usr/bin/python3 ]] || ! /usr/bin/python3 -c 'import matplotlib' 2> /dev/null; then
  echo "SKIPPED: /usr/bin/python3 with matplotlib not found (scripts/setup.sh installs python3-matplotlib)"
  exit 77
fi
exec /usr/bin/python3 "$(dirname "$0")/plots_test.py" "$1" "$2"
