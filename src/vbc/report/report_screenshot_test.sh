#!/usr/bin/env bash
# Screenshot test of `vbc report` in headless Chromium (ctest: report_screenshot_test).
#   report_screenshot_test.sh VBC REPORT_TEST_TOOL WORK_DIR
# Generates small inputs, runs `vbc eval` and `vbc report`, loads the page in headless Chromium
# and checks: Chromium exits 0, the page's own check says every <img> decoded, no JavaScript
# error (page counter and console log), the screenshot is a non-blank PNG.
# Exit 77 (ctest SKIP) only when VBC_SKIP_CHROMIUM=1 and Chromium is absent.
set -euo pipefail
vbc=$1 tool=$2 work=$3

fail() { echo "report_screenshot_test: FAIL: $*" >&2; exit 1; }

chromium=$(command -v chromium || command -v chromium-browser || true)
if [[ -z $chromium ]]; then
  if [[ ${VBC_SKIP_CHROMIUM:-0} == 1 ]]; then
    echo "report_screenshot_test: chromium not installed, skipped (VBC_SKIP_CHROMIUM=1)"
    exit 77
  fi
  fail "chromium is not installed (apt-get install chromium; scripts/setup installs it from scripts/packages.txt); set VBC_SKIP_CHROMIUM=1 to skip"
fi

rm -rf "$work"
mkdir -p "$work"
"$tool" make "$work/in"
# Eval again through the CLI (the tool's fixture already ran the library's Evaluate).
"$vbc" --log-level warn eval --truth "$work/in/gt" --result full="$work/in/full" \
  --result static="$work/in/static" -o "$work/eval" > /dev/null
"$vbc" --log-level warn report --eval "$work/eval" --truth "$work/in/gt" \
  --result full="$work/in/full" --result static="$work/in/static" --plan "$work/in/plan.json" \
  --title "Screenshot test" -o "$work/report.html"
[[ -s $work/report.html ]] || fail "vbc report wrote no $work/report.html"
# No URL outside the data: URIs (base64 may spell "http" by chance).
if sed 's/data:image\/[a-z]*;base64,[A-Za-z0-9+\/=]*//g' "$work/report.html" | grep -qE 'https?:|url\('; then
  fail "report.html refers to a URL"
fi

# A private profile keeps runs independent; --virtual-time-budget lets the load handler run
# before the DOM is dumped.
flags=(--headless --no-sandbox --disable-gpu --no-first-run --disable-extensions
       --disable-dev-shm-usage --hide-scrollbars --user-data-dir="$work/profile"
       --enable-logging=stderr --v=0 --virtual-time-budget=5000 --window-size=1280,2000)
url="file://$work/report.html"

set +e
timeout 60 "$chromium" "${flags[@]}" --dump-dom "$url" > "$work/dom.html" 2> "$work/dom.log"
rc=$?
timeout 60 "$chromium" "${flags[@]}" --screenshot="$work/screenshot.png" "$url" \
  > "$work/screenshot.log" 2>&1
rc2=$?
set -e
[[ $rc == 0 ]] || { tail -20 "$work/dom.log" >&2; fail "chromium --dump-dom exited $rc"; }
[[ $rc2 == 0 ]] || { tail -20 "$work/screenshot.log" >&2; fail "chromium --screenshot exited $rc2"; }

# The page's own checks.
ok=$(grep -o 'data-images-ok="[0-9]*/[0-9]*"' "$work/dom.html" | head -1 | sed 's/.*="\(.*\)"/\1/')
[[ -n $ok ]] || fail "the page's image check did not run (no data-images-ok in the DOM; see $work/dom.html)"
loaded=${ok%/*} total=${ok#*/}
echo "report_screenshot_test: images decoded: $loaded of $total"
[[ $total -gt 0 && $loaded == "$total" ]] || fail "only $loaded of $total images decoded"
errors=$(grep -o 'data-js-errors="[0-9]*"' "$work/dom.html" | head -1 | sed 's/.*="\(.*\)"/\1/')
[[ $errors == 0 ]] || fail "$errors JavaScript error(s) on the page"
if grep -E 'CONSOLE|Uncaught' "$work/dom.log" "$work/screenshot.log" | grep -qiE 'error|uncaught'; then
  grep -E 'CONSOLE|Uncaught' "$work/dom.log" "$work/screenshot.log" >&2
  fail "JavaScript errors in the console log"
fi

[[ -s $work/screenshot.png ]] || fail "no screenshot written"
"$tool" check-png "$work/screenshot.png" || fail "the screenshot is blank or unreadable"
echo "report_screenshot_test: OK ($work/screenshot.png)"
