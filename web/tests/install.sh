#!/usr/bin/env bash
# Install what the browser tests need on a clean machine, and nothing when it is already there:
# Debian's Chromium (apt; never a downloaded browser) and playwright-core (npm ci from the
# committed package-lock.json). Needs Node.js >= 20 and npm (on the machine image).
set -euo pipefail
cd "$(dirname "$0")"
if [ ! -x "${CHROMIUM:-/usr/bin/chromium}" ]; then
  echo "web/tests/install.sh: installing chromium (apt)"
  export DEBIAN_FRONTEND=noninteractive
  apt-get -o DPkg::Lock::Timeout=300 update -qq
  apt-get -o DPkg::Lock::Timeout=300 install -y -qq chromium >/dev/null
fi
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "web/tests/install.sh: node and npm are required (Node.js >= 20)" >&2
  exit 1
fi
want=$(node -p "require('./package-lock.json').packages['node_modules/playwright-core'].version")
have=$(node -p "try { require('./node_modules/playwright-core/package.json').version } catch (e) { '' }")
if [ "$want" != "$have" ]; then
  echo "web/tests/install.sh: npm ci (playwright-core $want)"
  npm ci --no-audit --no-fund --loglevel=error
fi
echo "web/tests/install.sh: $("${CHROMIUM:-/usr/bin/chromium}" --version 2>/dev/null | head -1), playwright-core $want, node $(node --version)"
