#!/usr/bin/env bash
# Command-line behaviour: exit codes, --json output, results files. One case per call:
#   cli_test.sh EMBANK DATA_DIR CASE
set -uo pipefail
embank=$1
data=$2
case=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
py=/usr/bin/python3
[ -x "$py" ] || py=python3

case "$case" in
  run_json)
    "$embank" run "$data/scenes/tiny.toml" -o "$tmp/out" --json >"$tmp/stdout" 2>"$tmp/stderr"
    rc=$?
    [ $rc -eq 0 ] || fail "exit code $rc: $(cat "$tmp/stderr")"
    # Exactly one JSON object on stdout, with the summary keys.
    "$py" - "$tmp/stdout" <<'PY' || fail "stdout is not one JSON object with the summary keys"
import json, sys
text = open(sys.argv[1]).read()
obj = json.loads(text)
assert isinstance(obj, dict)
for k in ("particles", "steps", "dt", "wall_s", "monitors"):
    assert k in obj, k
assert "top" in obj["monitors"]
assert text.strip().count("\n") == 0
PY
    [ -s "$tmp/out/results.h5" ] || fail "no results.h5"
    [ -s "$tmp/out/results.xdmf" ] || fail "no results.xdmf"
    [ -s "$tmp/out/summary.json" ] || fail "no summary.json"
    if command -v h5dump >/dev/null; then
      h5dump -a /status "$tmp/out/results.h5" | grep -q completed || fail "status attribute is not completed"
    fi
    ;;
  unstable_exit1)
    "$embank" run "$data/scenes/unstable.toml" -o "$tmp/out" --no-progress >"$tmp/stdout" 2>"$tmp/stderr"
    rc=$?
    [ $rc -eq 1 ] || fail "exit code $rc, expected 1"
    grep -q "step" "$tmp/stderr" && grep -q "particle" "$tmp/stderr" || fail "no diagnosis: $(cat "$tmp/stderr")"
    [ -s "$tmp/out/results.h5" ] || fail "no results file after the failure"
    if command -v h5dump >/dev/null; then
      h5dump -a /status "$tmp/out/results.h5" | grep -q failed || fail "status attribute is not failed"
      h5dump -a /diagnosis "$tmp/out/results.h5" | grep -q "particle" || fail "no diagnosis attribute"
    fi
    ;;
  calibrate_json)
    ex="$data/../../calibration/examples"
    "$embank" calibrate "$ex/strength.toml" --json >"$tmp/stdout" 2>"$tmp/stderr"
    rc=$?
    [ $rc -eq 0 ] || fail "exit code $rc: $(cat "$tmp/stderr")"
    "$py" - "$tmp/stdout" <<'PY' || fail "stdout is not one JSON object with the calibration keys"
import json, sys
text = open(sys.argv[1]).read()
obj = json.loads(text)
for k in ("parameters", "std_error", "correlation", "cost_initial", "cost_final", "iterations",
          "simulations", "wall_s"):
    assert k in obj, k
assert set(obj["parameters"]) == {"c_pa", "phi_deg"}
assert "alpha" in obj["drucker_prager"] and "kappa_pa" in obj["drucker_prager"]
assert text.strip().count("\n") == 0
PY
    "$embank" calibrate "$ex/damping.toml" --json >"$tmp/stdout" 2>"$tmp/stderr" || fail "damping: $(cat "$tmp/stderr")"
    "$py" -c 'import json,sys; o=json.load(open(sys.argv[1])); assert "a0_per_s" in o["rayleigh"] and "h" in o["parameters"]' \
      "$tmp/stdout" || fail "damping report lacks rayleigh or h"
    ;;
  calibrate_bad_csv_exit2)
    printf 'sigma_n_pa,tau_pa\n50000,30000\n100000,oops\n200000,90000\n' >"$tmp/shear.csv"
    printf 'format_version = 1\nkind = "strength"\n[strength]\ndata = "shear.csv"\n' >"$tmp/calib.toml"
    "$embank" calibrate "$tmp/calib.toml" --json >"$tmp/stdout" 2>"$tmp/stderr"
    rc=$?
    [ $rc -eq 2 ] || fail "exit code $rc, expected 2"
    grep -q "shear.csv:3" "$tmp/stderr" || fail "message lacks file:line: $(cat "$tmp/stderr")"
    grep -q "tau_pa" "$tmp/stderr" || fail "message lacks the column: $(cat "$tmp/stderr")"
    "$py" -c 'import json,sys; o=json.load(open(sys.argv[1])); assert o["exit_code"]==2' "$tmp/stdout" \
      || fail "--json did not print one error object"
    printf 'format_version = 1\nkind = "strength"\n[strength]\ndata = "shear.csv"\nlos = 1\n' >"$tmp/calib.toml"
    "$embank" calibrate "$tmp/calib.toml" >"$tmp/stdout" 2>"$tmp/stderr"
    [ $? -eq 2 ] || fail "unknown key: exit code not 2"
    grep -q "calib.toml:5" "$tmp/stderr" || fail "unknown key message lacks file:line: $(cat "$tmp/stderr")"
    ;;
  bad_scene_exit2)
    "$embank" scene check "$data/scenes/bad_nu.toml" >"$tmp/stdout" 2>"$tmp/stderr"
    rc=$?
    [ $rc -eq 2 ] || fail "exit code $rc, expected 2"
    grep -q "bad_nu.toml:12" "$tmp/stderr" || fail "message lacks file:line: $(cat "$tmp/stderr")"
    grep -q "materials\[0\].nu" "$tmp/stderr" || fail "message lacks the key path: $(cat "$tmp/stderr")"
    "$embank" run "$data/scenes/bad_nu.toml" -o "$tmp/out" --json >"$tmp/stdout" 2>"$tmp/stderr"
    rc=$?
    [ $rc -eq 2 ] || fail "run: exit code $rc, expected 2"
    "$py" -c 'import json,sys; o=json.load(open(sys.argv[1])); assert o["exit_code"]==2' "$tmp/stdout" \
      || fail "run --json did not print one error object"
    ;;
  missing_file_exit2)
    "$embank" scene check "$tmp/nope.toml" >/dev/null 2>"$tmp/stderr"
    rc=$?
    [ $rc -eq 2 ] || fail "exit code $rc, expected 2"
    grep -q "nope.toml" "$tmp/stderr" || fail "message does not name the file"
    ;;
  usage_exit2)
    "$embank" frobnicate >/dev/null 2>&1
    [ $? -eq 2 ] || fail "unknown subcommand: expected exit 2"
    "$embank" verify nosuchcase >/dev/null 2>"$tmp/stderr"
    [ $? -eq 2 ] || fail "unknown verify case: expected exit 2"
    grep -q "patch" "$tmp/stderr" || fail "unknown case message does not list the cases"
    ;;
  check_json)
    "$embank" scene check "$data/scenes/tiny.toml" --json >"$tmp/stdout" || fail "scene check failed"
    "$py" -c 'import json,sys; o=json.load(open(sys.argv[1])); assert o["lattice"]["re_ratio"]==2.9; assert o["time"]["courant"]==0.2' "$tmp/stdout" \
      || fail "resolved scene lacks the defaults"
    "$embank" scene schema --json >"$tmp/schema" || fail "schema --json failed"
    "$py" -c 'import json,sys; json.load(open(sys.argv[1]))' "$tmp/schema" || fail "schema is not JSON"
    ;;
  seismic_json)
    # The project's own motion, characterised and screened, each command one JSON object.
    "$embank" record synth --duration 10 --pga 0.3 --seed 7 -o "$tmp/synth.txt" --json >"$tmp/synth.json" \
      || fail "record synth failed"
    "$embank" record info "$tmp/synth.txt" --json >"$tmp/info.json" || fail "record info failed"
    "$py" -c 'import json,sys; o=json.load(open(sys.argv[1])); assert abs(o["pga_g"]-0.3)<1e-6, o["pga_g"]; assert o["npts"]>0' "$tmp/info.json" \
      || fail "record info JSON: $(cat "$tmp/info.json")"
    "$embank" record spectrum "$tmp/synth.txt" --periods 0.1,0.5,1.0 --json >"$tmp/spec.json" || fail "record spectrum failed"
    "$py" -c 'import json,sys; o=json.load(open(sys.argv[1])); assert len(o["psa_g"])==3' "$tmp/spec.json" || fail "spectrum JSON"
    "$embank" newmark "$tmp/synth.txt" --ky 0.1 --json >"$tmp/nm.json" || fail "newmark failed"
    "$py" -c 'import json,sys; o=json.load(open(sys.argv[1])); assert o["method"]=="rigid"; assert o["normal_cm"]>=0 and o["inverse_cm"]>=0' "$tmp/nm.json" \
      || fail "newmark JSON: $(cat "$tmp/nm.json")"
    printf 'not a record\n1 2 3\n' >"$tmp/bad.txt"
    "$embank" record info "$tmp/bad.txt" --json >/dev/null 2>"$tmp/stderr"
    [ $? -eq 2 ] || fail "a malformed record must exit 2: $(cat "$tmp/stderr")"
    grep -q "bad.txt" "$tmp/stderr" || fail "the error does not name the file"
    ;;
  *)
    fail "unknown case $case"
    ;;
esac
echo "ok: $case"
