# pre-commit (https://pre-commit.com) with local hooks only: the same tools CI runs, from Debian's
# packages (clang-format-14, python3-flake8), nothing downloaded. Enable with `pre-commit install`
# (Debian package pre-commit), or run the same checks by hand: bash scripts/lint.sh
repos:
  - repo: local
    hooks:
      - id: clang-format
        name: clang-format (C++)
        entry: clang-format-14 --dry-run --Werror
        language: system
        types_or: [c++]
      - id: flake8
        name: flake8 (Python)
        entry: /usr/bin/python3 -m flake8
        language: system
        types: [python]
      - id: trailing-whitespace
        name: no trailing whitespace (C++, Python, CMake, shell)
        entry: bash -c '! grep -nE "[[:space:]]+$" "$@"' --
        language: system
        files: \.(cpp|hpp|py|sh|cmake|txt)$
