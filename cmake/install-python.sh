#!/usr/bin/env bash
# Installs the Python module of BUILD_DIR (cmake --install, component python) where
# Debian's python3 finds it: PREFIX/lib/python3.X/dist-packages, PREFIX = /usr/local.
# The python3 first on PATH gets it too when it is another CPython of the same ABI
# (a pyenv 3.11, say), so that `python3 -c "import grantraj"` works in either.
# usage: cmake/install-python.sh BUILD_DIR
set -euo pipefail
dir=${1:?usage: cmake/install-python.sh BUILD_DIR}
module=$(ls "$dir"/python/grantraj.*.so 2>/dev/null | head -n 1 || true)
if [[ -z $module ]]; then
  echo "install-python: no Python module in $dir/python (pybind11-dev missing?); skipped" >&2
  exit 0
fi
SUDO=""
[[ $(id -u) -eq 0 ]] || SUDO=sudo
$SUDO cmake --install "$dir" --component python >/dev/null
other=$(command -v python3 || true)
if [[ -n $other && $(readlink -f "$other") != $(readlink -f /usr/bin/python3) ]]; then
  read -r suffix site < <("$other" -c \
    'import sysconfig; print(sysconfig.get_config_var("EXT_SUFFIX"), sysconfig.get_paths()["platlib"])' 2>/dev/null || true)
  if [[ -n ${suffix:-} && $module == *"$suffix" && -d ${site:-} && -w $site ]]; then
    install -m 644 "$module" "$site/"
  fi
fi
