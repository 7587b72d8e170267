#!/usr/bin/env bash
# The repository must stand on its own: no tracked file may refer to the design brief or the
# folder it came in, which are not part of the repository. Prints every offending line and
# exits 1 if there is one; exits 0 otherwise. Only tracked files are searched (git ls-files), so
# target/ and other untracked output are ignored.
set -euo pipefail
cd "$(dirname "$0")/.."

# Built from pieces so that this script does not match itself.
pattern='DESIGN''\.md\|shared''/'

# grep exits 1 when a batch of files has no match, so collect the output rather than trusting
# the exit status of xargs; files listed but missing from the work tree are skipped.
found=$(git ls-files -z | xargs -0 grep -nI -s -e "$pattern" -- || true)
if [ -n "$found" ]; then
  printf '%s\n' "$found"
  echo "check-standalone: the lines above refer to files outside the repository; point them at docs/ instead" >&2
  exit 1
fi
echo "check-standalone: no references to files outside the repository"
