# Shared harness of the process-level tests (sourced): counters, `expect`, `no_output`
# and the closing line. Sets G (the grantraj binary), SRC (the source tree) and T (a
# temporary directory removed on exit) from the script's arguments GRANTRAJ SOURCE_DIR.
G=$1
SRC=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }

# expect RC PATTERN DESC -- CMD...: runs CMD, checks exit code and that stderr+stdout match PATTERN.
expect() {
  local rc=$1 pat=$2 desc=$3
  shift 4
  local out got
  out=$("$@" 2>&1)
  got=$?
  if [[ $got -ne $rc ]]; then bad "$desc: exit $got, expected $rc; output: $out"; return; fi
  if [[ -n $pat ]] && ! grep -qE -- "$pat" <<<"$out"; then bad "$desc: output lacks /$pat/: $out"; return; fi
  ok
}
# no_output FILE DESC: the failed command left neither FILE nor a temporary beside it.
no_output() {
  if [[ -e $1 ]] || compgen -G "$(dirname "$1")/.*.tmp-*" >/dev/null; then bad "$2: output left behind"; else ok; fi
}
# finish: the closing line CTest's log shows, and the exit status.
finish() {
  echo "$pass passed, $fail failed"
  [[ $fail -eq 0 ]]
}
