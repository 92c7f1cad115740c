#!/usr/bin/env bash
# Process-level tests of the grantraj command: exit codes, messages that name the
# file and line, no output left behind on failure, pipes, determinism.
# usage: test_cli.sh GRANTRAJ SOURCE_DIR
set -u
source "$(dirname "$0")/harness.sh"

DUMP_GZ=$SRC/datasets/lammps/sheared_box/dump.sheared.gz
# Three frames of the shipped dump: UNITS (2 lines, first frame only), TIME, TIMESTEP,
# NUMBER OF ATOMS (2 lines each), BOX BOUNDS (4), ATOMS header, 362 atom lines.
zcat "$DUMP_GZ" | head -n $((375 + 2 * 373)) >"$T/small.dump"
awk '/^ITEM: TIME$/ {getline; next} {print}' "$T/small.dump" >"$T/notime.dump"
gzip -n -c "$T/small.dump" >"$T/small.dump.gz"

# --- the command line ---
expect 0 '^grantraj [0-9]+\.[0-9]+\.[0-9]+' "--version" -- "$G" --version
expect 2 'usage: grantraj TOOL' "no arguments" -- "$G"
expect 2 "unknown tool 'frobnicate'" "unknown tool" -- "$G" frobnicate
expect 2 'grantraj import-lammps: .*--bogus' "unknown option" -- "$G" import-lammps --bogus "$T/small.dump"
expect 2 'grantraj import-lammps: .*--dt' "bad option value" -- "$G" import-lammps --dt -1 "$T/small.dump"
expect 0 'Example' "help CMD" -- "$G" help import-lammps
expect 0 'Example' "CMD --help" -- "$G" show --help
expect 0 'grantraj 0' "CMD --version" -- "$G" export --version
if diff <("$G" help import-lammps) <("$G" import-lammps --help) >/dev/null; then ok; else bad "help CMD differs from CMD --help"; fi
expect 2 'pass --dt' "no time information" -- "$G" import-lammps "$T/notime.dump" -o "$T/notime.h5"
no_output "$T/notime.h5" "no time information"

# --- good input ---
expect 0 '' "import plain" -- "$G" import-lammps --dt 0.02 "$T/small.dump" -o "$T/a.h5"
expect 0 '' "import without ITEM: TIME, with --dt" -- "$G" import-lammps --dt 0.02 "$T/notime.dump" -o "$T/nt.h5"
if [[ $("$G" export "$T/nt.h5" lees_edwards/strain | sed -n 3p) == $'100000\t2000\t0' ]]; then ok; else bad "time = step * dt"; fi
expect 0 '362 particles, 3 frames' "show" -- "$G" show "$T/a.h5"
expect 0 'import-lammps --dt 0.02' "show lists provenance" -- "$G" show "$T/a.h5"
expect 0 '' "import gzip" -- "$G" import-lammps --dt 0.02 "$T/small.dump.gz" -o "$T/b.h5"
if cmp -s "$T/a.h5" "$T/b.h5"; then bad "plain and gzip imports should differ only in provenance"; else ok; fi
mv "$T/b.h5" "$T/b1.h5"
"$G" import-lammps --dt 0.02 "$T/small.dump.gz" -o "$T/b.h5"
if cmp -s "$T/b.h5" "$T/b1.h5"; then ok; else bad "the same import twice gives different bytes"; fi
"$G" import-lammps --dt 0.02 --no-provenance "$T/small.dump" -o "$T/np1.h5"
"$G" import-lammps --dt 0.02 --no-provenance "$T/small.dump.gz" -o "$T/np2.h5" --threads 1
if [[ $("$G" export "$T/np1.h5" position --frame 2 | tail -n +2 | md5sum) == $("$G" export "$T/np2.h5" position --frame 2 | tail -n +2 | md5sum) ]]; then ok; else bad "gzip and plain give different positions"; fi

out=$("$G" import-lammps "$DUMP_GZ" --dt 0.02 - | "$G" show -)
if grep -q 'trajectory: 362 particles, 101 frames' <<<"$out" && grep -q '5 flips' <<<"$out"; then ok; else bad "pipe import | show: $out"; fi
out=$(cat "$T/small.dump" | "$G" import-lammps --dt 0.02 | "$G" show)
if grep -q '362 particles, 3 frames' <<<"$out"; then ok; else bad "stdin defaults: $out"; fi

out=$("$G" export "$T/a.h5" lees_edwards/strain)
if [[ $(sed -n 2p <<<"$out") == $'step\ttime[tau]\tstrain[1]' && $(wc -l <<<"$out") -eq 5 ]]; then ok; else bad "export strain: $out"; fi
out=$("$G" export "$T/a.h5" position --particle 1 --csv)
if [[ $(sed -n 2p <<<"$out") == 'step,time[tau],position_x[d],position_y[d],position_z[d]' ]] &&
  [[ $(sed -n 3p <<<"$out") == 100000,2100,2.5074637276567548,0.15629220300287155,0.90758987601330343 ]]; then ok; else bad "export particle: $out"; fi
expect 2 'choose --frame K or --particle ID' "export per-particle needs a choice" -- "$G" export "$T/a.h5" velocity
expect 1 "no dataset or group 'nothing'" "export missing dataset" -- "$G" export "$T/a.h5" nothing

# --- bad input: exit 1, file and line named, nothing written ---
: >"$T/empty.dump"
expect 1 'empty dump: no ITEM: TIMESTEP found: .*empty.dump' "empty file" -- "$G" import-lammps --dt 0.02 "$T/empty.dump" -o "$T/o1.h5"
no_output "$T/o1.h5" "empty file"
head -n $((1121 - 100)) "$T/small.dump" >"$T/trunc.dump"
expect 1 'truncated frame 2 \(timestep 105000\): file ends after 262 of 362 atoms: .*trunc.dump:1021' "truncated last frame" -- \
  "$G" import-lammps --dt 0.02 "$T/trunc.dump" -o "$T/o2.h5"
no_output "$T/o2.h5" "truncated"
expect 1 'lacks column\(s\) fx fy fz needed for force: .*small.dump:1' "missing column" -- \
  "$G" import-lammps --dt 0.02 --require force "$T/small.dump" -o "$T/o3.h5"
no_output "$T/o3.h5" "missing column"
sed '400s/^\([0-9]* [0-9]* \)[^ ]*/\1abc/' "$T/small.dump" >"$T/nonnum.dump"
expect 1 "column 'x' holds a non-numeric value 'abc' \(frame 1 \(timestep 102500\)\): .*nonnum.dump:400" "non-numeric" -- \
  "$G" import-lammps --dt 0.02 "$T/nonnum.dump" -o "$T/o4.h5"
no_output "$T/o4.h5" "non-numeric"
sed '20s/^\(\([^ ]* \)\{8\}\)[^ ]*/\1nan/' "$T/small.dump" >"$T/nan.dump"
expect 1 "column 'vx' holds a non-finite value \(frame 0 \(timestep 100000\)\): .*nan.dump:20" "NaN" -- \
  "$G" import-lammps --dt 0.02 "$T/nan.dump" -o "$T/o5.h5"
no_output "$T/o5.h5" "NaN"
awk 'NR==754{print 361; next} NR==770{next} {print}' "$T/small.dump" >"$T/count.dump"
expect 1 'frame 2 \(timestep 105000\) has 361 atoms, frame 0 \(timestep [0-9]+\) had 362: .*--frames A:B.*count.dump:749' "atom count differs" -- \
  "$G" import-lammps --dt 0.02 "$T/count.dump" -o "$T/o6.h5"
no_output "$T/o6.h5" "atom count"
# Selections on the command line: the changed frame left out, or the atom left out.
expect 0 "" "--frames before the change" -- "$G" import-lammps -q --dt 0.02 --frames :2 "$T/count.dump" -o "$T/o6a.h5"
"$G" show "$T/o6a.h5" | grep -q "362 particles, 2 frames" && ok || bad "--frames :2 did not give 2 frames of 362"
expect 2 "--frames: expected A:B" "--frames without a colon" -- "$G" import-lammps --dt 0.02 --frames 3 "$T/small.dump" -o "$T/o6b.h5"
expect 2 "--steps: the range '9:2' is empty" "an empty --steps" -- "$G" import-lammps --dt 0.02 --steps 9:2 "$T/small.dump" -o "$T/o6b.h5"
expect 1 "no frame of the dump is in the selection" "nothing selected" -- "$G" import-lammps --dt 0.02 --frames 7: "$T/small.dump" -o "$T/o6b.h5"
no_output "$T/o6b.h5" "selections"
expect 0 "" "--type before the input" -- "$G" import-lammps -q --dt 0.02 --type 1 "$T/small.dump" -o "$T/o6c.h5"
expect 2 "--type: expected atom types like 1 or 1,3, got '1,x'" "a bad --type" -- \
  "$G" import-lammps --dt 0.02 --type 1,x "$T/small.dump" -o "$T/o6b.h5"
cp "$T/small.dump.gz" "$T/corrupt.dump.gz"
printf '\xde\xad\xbe\xef\xde\xad\xbe\xef' | dd of="$T/corrupt.dump.gz" bs=1 seek=20000 conv=notrunc status=none
expect 1 'gzip.*corrupt.dump.gz' "corrupt gzip" -- "$G" import-lammps --dt 0.02 "$T/corrupt.dump.gz" -o "$T/o7.h5"
no_output "$T/o7.h5" "corrupt gzip"
expect 1 'not an HDF5 file: .*small.dump' "show a text file" -- "$G" show "$T/small.dump"
expect 1 'not an HDF5 document: stdin' "show text through a pipe" -- bash -c "cat '$T/small.dump' | '$G' show -"
# A regular file redirected into stdin is opened as that file, and named.
expect 1 'not an HDF5 file: .*small.dump' "show text on stdin" -- bash -c "'$G' show - < '$T/small.dump'"
expect 1 'cannot open: No such file or directory: .*missing.dump' "missing input" -- "$G" import-lammps --dt 0.02 "$T/missing.dump" -o "$T/o8.h5"
expect 1 'output directory does not exist' "bad output dir" -- "$G" import-lammps --dt 0.02 "$T/small.dump" -o "$T/nodir/x.h5"

finish
