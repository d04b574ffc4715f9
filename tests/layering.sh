#!/usr/bin/env bash
# The layering rules docs/ARCHITECTURE.md states, checked on the sources:
# - no task's name is compared outside core/tasks/ (a new task or a user's
#   room file needs no edits elsewhere: the task says what differs);
# - core/learn includes nothing from datasets/ (it depends on core and torch).
# Usage: tests/layering.sh SOURCE_DIR. Exit 1 with the offending lines.
set -u
cd "$1" || exit 2
status=0
names='grasp|push-easy|push-hard|nav'
hits=$(grep -rnE "([=!]=|\bcompare\()\s*\"($names)\"|\"($names)\"\s*[=!]=" \
         --include='*.cpp' --include='*.h' app ui core datasets devices | grep -v '^core/tasks/')
if [ -n "$hits" ]; then
  echo "a task's name is compared outside core/tasks/ (give the task a property instead):"
  echo "$hits"
  status=1
fi
hits=$(grep -rnE '#include\s*"datasets/' core/learn)
if [ -n "$hits" ]; then
  echo "core/learn includes datasets/:"
  echo "$hits"
  status=1
fi
exit $status
