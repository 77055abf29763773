#!/bin/sh
# Run the binding's unittest suite with Debian's Python (numpy present) and again with
# numpy disabled (and with any other python3 on PATH), saying which interpreter ran.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
export PYTHONPATH="$here${PYTHONPATH:+:$PYTHONPATH}"
status=0
run() {
  label=$1; shift
  echo "check-python: $label"
  "$@" -m unittest discover -s "$here/tests" -t "$here" || status=1
}
if [ -x /usr/bin/python3 ]; then
  run "/usr/bin/python3 (numpy: $(/usr/bin/python3 -c 'import numpy; print(numpy.__version__)' 2>/dev/null || echo absent))" /usr/bin/python3
  SHELLFRAG_NO_NUMPY=1 run "/usr/bin/python3 with SHELLFRAG_NO_NUMPY=1 (numpy disabled)" /usr/bin/python3
fi
other=$(command -v python3 || true)
if [ -n "$other" ] && [ "$(readlink -f "$other")" != "$(readlink -f /usr/bin/python3 2>/dev/null || echo none)" ]; then
  run "$other (numpy: $("$other" -c 'import numpy; print(numpy.__version__)' 2>/dev/null || echo absent))" "$other"
fi
exit $status
