# Sourced by build-wheels and wheel-check: find_python 3.11 prints the path of a base (non-venv)
# interpreter of that version (under pyenv, else on PATH), or nothing.
find_python() {
  local v=$1 p
  for p in "${PYENV_ROOT:-$HOME/.pyenv}"/versions/"$v".*/bin/python"$v" $(type -ap "python$v"); do
    if [ -x "$p" ] && "$p" -c 'import sys; assert sys.prefix == sys.base_prefix' 2>/dev/null; then
      echo "$p"; return
    fi
  done
}
