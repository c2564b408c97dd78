#!/usr/bin/env bash
# Makes sure the system packages tonekit needs are present, installing them when it can.
#
#   headless OpenGL: EGL + Mesa (libegl1, libegl-mesa0, libgl1-mesa-dri). moderngl renders
#                    through EGL; on a machine without a GPU, Mesa's llvmpipe does the work.
#   python3-venv:    only while the virtual environment ($VENV, default .venv) does not exist
#                    yet and $PYTHON (default python3) cannot make one (Debian ships venv apart).
#
# When something is missing and this user can install (root, or `sudo -n true` works) and
# apt-get exists, it says what it installs and installs it with apt-get. Otherwise it prints
# the command to run. TONEKIT_NO_INSTALL=1 only checks.
#
# With --browser it also checks what the export and studio suites use (pytest -m browser):
#   chromium:        Debian's headless browser, driven by Playwright (never its own download)
#   glslang-tools:   glslangValidator, the GLSL ES compile check of the GLSL export
#   npm:             installs three.js from the npm registry into tonekit's cache
# Exit status: 0 when everything is present (or was installed), 1 when something is missing.
set -u

PYTHON=${PYTHON:-python3}
VENV=${VENV:-.venv}
BROWSER=0
for arg in "$@"; do
  case "$arg" in
    --browser) BROWSER=1 ;;
    *) echo "check_system.sh: unknown argument $arg" >&2; exit 2 ;;
  esac
done

missing_packages() {
  local missing=()
  have_lib() { ldconfig -p 2>/dev/null | grep -q "$1"; }
  have_lib 'libEGL.so.1' || missing+=(libegl1)
  have_lib 'libEGL_mesa.so.0' || missing+=(libegl-mesa0)
  # The DRI/gallium drivers live outside ldconfig's cache: look for them on disk.
  local found_dri=no f
  for f in /usr/lib/*/dri/swrast_dri.so /usr/lib/dri/swrast_dri.so /usr/lib/*/libgallium*.so; do
    [ -e "$f" ] && found_dri=yes && break
  done
  [ "$found_dri" = yes ] || missing+=(libgl1-mesa-dri)
  if [ ! -x "$VENV/bin/python" ] && command -v "$PYTHON" >/dev/null 2>&1 &&
    ! "$PYTHON" -c 'import ensurepip, venv' >/dev/null 2>&1; then
    missing+=(python3-venv)
  fi
  if [ "$BROWSER" = 1 ]; then
    [ -x /usr/bin/chromium ] || missing+=(chromium)
    command -v glslangValidator >/dev/null 2>&1 || missing+=(glslang-tools)
    command -v npm >/dev/null 2>&1 || missing+=(npm)
  fi
  echo "${missing[*]:-}"
}

# How this user can run apt-get as root: "" (is root), "sudo -n" (passwordless sudo), or no way.
apt_runner() {
  command -v apt-get >/dev/null 2>&1 || return 1
  if [ "$(id -u)" = 0 ]; then
    echo ""
  elif command -v sudo >/dev/null 2>&1 && sudo -n true >/dev/null 2>&1; then
    echo "sudo -n"
  else
    return 1
  fi
}

missing=$(missing_packages)
[ -z "$missing" ] && exit 0

explain() {
  echo "tonekit: system packages missing: $missing (headless OpenGL needs EGL and Mesa;" \
    "the browser suites chromium, glslang-tools, npm)" >&2
  echo "install them with:  sudo apt-get install -y $missing" >&2
}

if [ "${TONEKIT_NO_INSTALL:-0}" != 0 ] || ! runner=$(apt_runner); then
  explain
  exit 1
fi

echo "tonekit: installing system packages with apt-get: $missing" >&2
# shellcheck disable=SC2086  # $runner and $missing are word lists on purpose
if ! $runner apt-get update -qq >&2 ||
  ! $runner env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    $missing >&2; then
  echo "tonekit: apt-get could not install: $missing" >&2
  explain
  exit 1
fi
missing=$(missing_packages)
if [ -n "$missing" ]; then
  echo "tonekit: still missing after apt-get: $missing" >&2
  explain
  exit 1
fi
echo "tonekit: system packages installed" >&2
exit 0
