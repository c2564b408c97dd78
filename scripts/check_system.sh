#!/usr/bin/env bash
# Checks that the system libraries behind headless OpenGL (EGL + Mesa) are present.
# moderngl renders through EGL; on a machine without a GPU, Mesa's llvmpipe does the work.
set -u
missing=()
have_lib() { ldconfig -p 2>/dev/null | grep -q "$1"; }
have_lib 'libEGL.so.1' || missing+=(libegl1)
have_lib 'libEGL_mesa.so.0' || missing+=(libegl-mesa0)
# The DRI/gallium drivers live outside ldconfig's cache: look for them on disk.
found_dri=no
for f in /usr/lib/*/dri/swrast_dri.so /usr/lib/dri/swrast_dri.so /usr/lib/*/libgallium*.so; do
  [ -e "$f" ] && found_dri=yes && break
done
[ "$found_dri" = yes ] || missing+=(libgl1-mesa-dri)
if [ ${#missing[@]} -gt 0 ]; then
  echo "tonekit: headless OpenGL needs EGL and Mesa; missing: ${missing[*]}" >&2
  echo "install them with:  sudo apt-get install -y ${missing[*]}" >&2
  exit 1
fi
exit 0
