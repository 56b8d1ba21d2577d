#!/usr/bin/env bash
# Vendor the browser assets the built book needs, so that a page loads nothing
# from the network: MathJax 3, require.js, the ipywidgets html-manager and Font Awesome's CSS
# (and axe-core for the browser suite's accessibility scan, outside the site).
# Tarballs come from the npm registry (`npm pack`) into .cache/npm/ and are
# unpacked into _assets/vendor/, which _config.yml copies to _build/html/vendor/
# (html_extra_path). Both folders are gitignored. Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."

MATHJAX=mathjax@3.2.2
REQUIREJS=requirejs@2.3.8
HTML_MANAGER=@jupyter-widgets/html-manager@1.0.15
# the icon font of the theme (pydata-sphinx-theme 0.17 bundles Font Awesome 6.5.2 as a 1.5 MB
# script that draws every icon as SVG; its CSS + web fonts are ~0.3 MB, see pputils.interactive.explorer)
FONTAWESOME=@fortawesome/fontawesome-free@6.5.2
# not for the site: the accessibility checker the browser suite injects into each page
# (tests/browser/site_checks.py), unpacked into .cache/axe-core/
AXE=axe-core@4.14.1

cache=.cache/npm
out=_assets/vendor
stamp="$out/.stamp-$(cat scripts/vendor-assets.sh scripts/widgets-shim.js | md5sum | cut -c1-12)"
[ -f "$stamp" ] && [ -f .cache/axe-core/axe.min.js ] && exit 0   # axe-core lies outside $out

mkdir -p "$cache"
unpack() {  # unpack SPEC DEST [PATH-IN-PACKAGE...]
  local spec=$1 dest=$2; shift 2
  local name=${spec%@*} version=${spec##*@}
  local tgz; tgz=$(echo "${name#@}" | tr / -)-$version.tgz    # npm pack's file name
  [ -f "$cache/$tgz" ] || (cd "$cache" && npm pack --silent "$spec" >/dev/null)
  local tmp; tmp=$(mktemp -d)
  tar -xzf "$cache/$tgz" -C "$tmp"
  rm -rf "$dest"; mkdir -p "$dest"
  for p in "$@"; do
    mkdir -p "$dest/$(dirname "$p")"
    cp -r "$tmp/package/$p" "$dest/$p"
  done
  rm -rf "$tmp"
}

rm -rf "$out"
# MathJax: the combined bundle plus the components it loads lazily
# (CHTML fonts, the a11y/menu extensions and the speech rule engine).
unpack "$MATHJAX" "$out/mathjax" es5/tex-mml-chtml.js es5/input es5/output/chtml es5/a11y es5/sre es5/ui es5/adaptors LICENSE package.json
unpack "$REQUIREJS" "$out/requirejs" require.js package.json
unpack "$HTML_MANAGER" "$out/html-manager" dist package.json
unpack "$FONTAWESOME" "$out/fontawesome" css/all.min.css webfonts LICENSE.txt
unpack "$AXE" .cache/axe-core axe.min.js LICENSE
cp scripts/widgets-shim.js "$out/"
find "$out" -name "*.map" -delete   # source maps: not needed to view pages
touch "$stamp"
echo "vendored assets into $out"
