#!/usr/bin/env bash
# Rebuilds src/report/vendor/three.min.js: the parts of three.js (npm `three`, MIT, its
# licence beside it as three-LICENSE) that the 3D views use, listed in
# tools/three-entry.js, bundled and minified by esbuild into one script that defines the
# global THREE. The 3D pages inline it, so that they work offline.
set -euo pipefail
cd "$(dirname "$0")/.."
work=$(mktemp -d)
version=${THREE_VERSION:-0.188.0}
npm install --silent --prefix "$work" "three@$version" esbuild@0.28
cp tools/three-entry.js "$work/entry.js"
(cd "$work" && npx esbuild entry.js --bundle --minify --format=iife --global-name=THREE \
  --legal-comments=none --outfile=three.min.js)
{ printf '/* three.js r%s (MIT, see three-LICENSE), the subset in tools/three-entry.js */\n' "${version#0.}"; cat "$work/three.min.js"; } > src/report/vendor/three.min.js
cp "$work/node_modules/three/LICENSE" src/report/vendor/three-LICENSE
rm -rf "$work"
