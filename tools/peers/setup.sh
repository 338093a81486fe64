# Sourced by the side-by-side scripts, from the repository's root: `peers_setup MODULES PACKAGE...`
# makes the peers' Python environment in target/peers-venv (`venv`) unless it can already import
# every one of MODULES (comma-separated), installing PACKAGE... from PyPI; builds fuji (`fuji`);
# and sets `pin` to the command that pins a process to core 1 (empty without taskset).
peers_setup() {
  local modules=$1
  shift
  venv=target/peers-venv
  if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import $modules" 2>/dev/null; then
    [ -x "$venv/bin/python" ] || python3 -m venv "$venv"
    "$venv/bin/pip" install -q "$@"
  fi
  cargo build --release -q -p fuji-harness
  fuji=target/release/fuji
  pin="taskset -c 1"
  command -v taskset >/dev/null || pin=""
}
