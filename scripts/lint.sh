#!/usr/bin/env bash
# Style and lint checks, as CI runs them (.ci/run):
#   scripts/lint.sh            clang-format (every tracked C++ file) and flake8 (every tracked .py)
#   scripts/lint.sh --fix      reformat the C++ files in place instead of checking them
#   scripts/lint.sh --tidy     also clang-tidy (.clang-tidy's bug-finding checks) over src/ and apps/,
#                              using build/compile_commands.json (run scripts/build.sh first)
# Needs clang-format-14, python3-flake8 and, for --tidy, clang-tidy-14 (scripts/install-deps.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
fix=0 tidy=0
for a in "$@"; do
  case "$a" in
    --fix) fix=1 ;;
    --tidy) tidy=1 ;;
    -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
    *) echo "lint: unknown argument '$a' (see --help)" >&2; exit 2 ;;
  esac
done
cf=$(command -v clang-format-14 || command -v clang-format) ||
  { echo "lint: clang-format-14 not found (bash scripts/install-deps.sh)" >&2; exit 1; }
mapfile -t cxx < <(git ls-files '*.cpp' '*.hpp' '*.h')
status=0
if ((fix)); then
  "$cf" -i "${cxx[@]}"
  echo "lint: clang-format applied to ${#cxx[@]} files"
elif ! "$cf" --dry-run --Werror "${cxx[@]}"; then
  echo "lint: clang-format differences above; fix with: bash scripts/lint.sh --fix" >&2
  status=1
else
  echo "lint: clang-format clean (${#cxx[@]} files)"
fi
mapfile -t py < <(git ls-files '*.py')
if /usr/bin/python3 -m flake8 "${py[@]}"; then
  echo "lint: flake8 clean (${#py[@]} files)"
else
  status=1
fi
if ((tidy)); then
  ct=$(command -v clang-tidy-14 || command -v clang-tidy) ||
    { echo "lint: clang-tidy-14 not found" >&2; exit 1; }
  [[ -f build/compile_commands.json ]] || { echo "lint: build/compile_commands.json missing: bash scripts/build.sh" >&2; exit 1; }
  mapfile -t units < <(git ls-files 'src/*.cpp' 'apps/*.cpp')
  if printf '%s\n' "${units[@]}" | xargs -P "$(nproc)" -n 4 "$ct" -p build --quiet; then
    echo "lint: clang-tidy clean (${#units[@]} files)"
  else
    status=1
  fi
fi
exit "$status"
