# Sourced by build-wheels and wheel-check: find_python 3.11 prints that interpreter's path
# (python3.11 on PATH, else under pyenv), or nothing.
find_python() {
  local v=$1 p
  if command -v "python$v" >/dev/null; then command -v "python$v"; return; fi
  for p in "${PYENV_ROOT:-$HOME/.pyenv}"/versions/"$v".*/bin/python"$v"; do
    [ -x "$p" ] && { echo "$p"; return; }
  done
}
