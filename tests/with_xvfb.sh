#!/bin/sh
# Runs a command in a fresh virtual X server (a real GLX display, llvmpipe).
# PACSTUDIO_XVFB_PRELOAD (the sanitizer build's tests set it) is preloaded
# into the command, not into the X server.
if [ -n "${PACSTUDIO_XVFB_PRELOAD:-}" ]; then
  set -- env "LD_PRELOAD=$PACSTUDIO_XVFB_PRELOAD" "$@"
fi
exec xvfb-run --auto-servernum --server-args="-screen 0 1600x1000x24 -nolisten tcp" "$@"
