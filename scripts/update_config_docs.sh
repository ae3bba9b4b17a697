#!/usr/bin/env bash
# Regenerate the key table at the end of docs/config.md from the code (build/granseg first).
set -euo pipefail
cd "$(dirname "$0")/.."
doc=docs/config.md
head=$(grep -n '^| key | type | default | meaning | allowed |$' "$doc" | cut -d: -f1)
{ head -n $((head - 1)) "$doc"; ./build/granseg config-reference; } > "$doc.tmp"
mv "$doc.tmp" "$doc"
