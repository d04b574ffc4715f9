#!/bin/sh
# Runs a command in a fresh virtual X server (a real GLX display, llvmpipe).
exec xvfb-run --auto-servernum --server-args="-screen 0 1600x1000x24 -nolisten tcp" "$@"
