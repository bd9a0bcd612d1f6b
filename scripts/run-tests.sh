#!/usr/bin/env bash
# The README's test command: install sdflang with its test extras, then run the suite.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet ".[test]"
python3 -P -m pytest -q  # -P: test the installed package, not the source folder
