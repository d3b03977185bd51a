#!/usr/bin/env bash
# `pip install --no-build-isolation .` offline into a fresh virtual environment (with Debian's
# numpy), reusing the CMake build folder, then the package imported and used from elsewhere.
#   tests/python/pip_install.sh PYTHON SOURCE_DIR BUILD_DIR
set -euo pipefail
python="$1" source="$2" build="$3"
venv="$build/pip-test/venv"
rm -rf "$build/pip-test" && mkdir -p "$build/pip-test"
"$python" -m venv --system-site-packages "$venv"
LANDSCAPE_BUILD_DIR="$build" "$venv/bin/pip" install --no-build-isolation --no-index --quiet \
  --no-cache-dir "$source"
rm -rf "$source/python/landscape_slam.egg-info" "$source/build/lib" 2>/dev/null || true
cd "$build/pip-test"
"$venv/bin/python" - "$source" <<'PY'
import sys, numpy as np, landscape
assert "site-packages" in landscape.__file__, landscape.__file__
scans = sum(1 for _ in landscape.read_log(sys.argv[1] + "/data/sample/sample.log"))
assert scans == 300, scans
print("pip-installed landscape:", landscape.__file__, scans, "scans")
PY
