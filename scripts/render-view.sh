#!/usr/bin/env bash
# Renders a page written by `lode view` (or --view) to a PNG with headless Chromium from Debian:
#   scripts/render-view.sh VIEW.html OUT.png [WIDTHxHEIGHT] [HASH]
# HASH is what the page reads after '#' (see viewer/view.js), e.g.
#   'camera=500100,6999400,900,500100,7000100,250&hide=ghost,panels'
# Chromium runs with --headless --no-sandbox --disable-gpu (WebGL through its software
# renderer), a fresh --user-data-dir and a fixed window size, and waits (virtual time) until the
# page has drawn. Needs the chromium package (scripts/setup.sh installs it when it can).
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 VIEW.html OUT.png [WIDTHxHEIGHT] [HASH]" >&2
  exit 2
fi
view="$1"
out="$2"
size="${3:-1200x800}"
hash="${4:-}"
chromium="${CHROMIUM:-$(command -v chromium || true)}"
if [ -z "$chromium" ]; then
  echo "render-view: chromium is not installed (apt-get install chromium)" >&2
  exit 2
fi
[ -f "$view" ] || { echo "render-view: $view: no such file" >&2; exit 2; }
case "$size" in
  *x*) w="${size%x*}"; h="${size#*x}" ;;
  *) echo "render-view: size must be WIDTHxHEIGHT, got $size" >&2; exit 2 ;;
esac
abs="$(cd "$(dirname "$view")" && pwd)/$(basename "$view")"
url="file://$abs"
[ -n "$hash" ] && url="$url#$hash"
profile="$(mktemp -d)"
outdir="$(cd "$(dirname "$out")" && pwd)"
tmp="$outdir/.render-view.$$.png"
trap 'rm -rf "$profile" "$tmp"' EXIT
# The page decodes its buffers asynchronously: the virtual-time budget lets it finish before the
# screenshot (virtual time runs ahead as soon as the page is idle, so a small page is quick).
"$chromium" --headless --no-sandbox --disable-gpu --user-data-dir="$profile" --hide-scrollbars \
  --window-size="$w,$h" --force-device-scale-factor=1 --virtual-time-budget="${RENDER_BUDGET_MS:-60000}" \
  --screenshot="$tmp" "$url" >/dev/null 2>"$profile/stderr" || {
  cat "$profile/stderr" >&2
  echo "render-view: chromium failed" >&2
  exit 1
}
[ -s "$tmp" ] || { cat "$profile/stderr" >&2; echo "render-view: no screenshot written" >&2; exit 1; }
mv "$tmp" "$out"
echo "$out: ${w}x${h} render of $view"
