#!/usr/bin/env bash
# Build editors/vscode/sdflang-VERSION.vsix: installs the extension's npm packages (the language
# client, and vsce, the packaging tool), then packages. Needs node and npm; install the result with
#   code --install-extension editors/vscode/sdflang-0.1.0.vsix
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v npm >/dev/null 2>&1; then
    echo "build-vsix: npm is not installed (the packaging tool, vsce, runs on node)" >&2
    exit 2
fi
npm install --no-audit --no-fund
npx vsce package --allow-missing-repository --skip-license
