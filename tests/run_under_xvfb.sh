#!/bin/sh
# Runs a command with DISPLAY set to a private Xvfb server (24-bit depth: lavapipe reports no
# surface formats at 16), started here and stopped afterwards. Xvfb picks a free display number
# and reports it through -displayfd once it is ready, so parallel tests never collide.
set -u
ready=$(mktemp)
Xvfb -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp 3>"$ready" 2>/dev/null &
xvfb=$!
i=0
while [ ! -s "$ready" ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
if [ ! -s "$ready" ]; then
  echo "run_under_xvfb: Xvfb did not start" >&2
  kill $xvfb 2>/dev/null
  rm -f "$ready"
  exit 1
fi
DISPLAY=":$(head -n 1 "$ready")" "$@"
rc=$?
kill $xvfb 2>/dev/null
wait $xvfb 2>/dev/null
rm -f "$ready"
exit $rc
