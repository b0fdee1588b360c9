#!/usr/bin/env bash
# CLI sweep benchmark (docs/benchmarks.md, "CLI sweep (issue 4)").
#
#   bench/cli_sweep.sh            # from the repository root
#   RUNS=9 bench/cli_sweep.sh     # more runs per command (default 5)
#   PERF=1 bench/cli_sweep.sh     # also `perf record` runs (a) and (b) (needs perf)
#   ROUNDS=5 bench/cli_sweep.sh   # also ROUNDS interleaved rounds a, c, b, d (each once,
#                                 # /usr/bin/time), with the ratios c/a and d/b of each round:
#                                 # on a loaded machine the load drifts less within a round
#   TRACE=1 bench/cli_sweep.sh    # also where replacing the previous output goes: strace -T of
#                                 # eca's rename and numpy's open(O_TRUNC), eca to /dev/null, to
#                                 # a new file and over its old one, and a rename over a flushed
#                                 # file against one over a dirty file (needs strace)
#   FRESH=1 bench/cli_sweep.sh    # remove each command's output file before each timed run
#                                 # (untimed): every command writes a new file instead of
#                                 # replacing the 76 MB one of its previous run, which costs
#                                 # the file system 0.02-0.18 s on this VM (freeing the old
#                                 # file's pages and blocks) in either program
#
# Times, end to end (process start to exit, output written to a file in
# $TMPDIR or /tmp):
#   (a) eca sweep, all columns           (b) eca sweep, 8 columns
#   (c) bench/numpy_sweep.py, all cols   (d) bench/numpy_sweep.py, 8 columns
#   (e1) eca sweep --columns camera             no camera geometry at all, 2 short cells per row
#   (e2) eca sweep --columns view_direction_deg  the full geometry of every camera, 1 float cell
# and prints the median and min wall time and the mean CPU time of each,
# and the ratios numpy / eca. (e1) and (e2)
# separate the cost of the geometry from the cost of formatting.
#
# It makes a RELEASE build (`cargo build --release -p eca-cli`); it is a
# manual benchmark and is not run in CI. Needs python3 with numpy, jq, and
# hyperfine (apt-get install hyperfine) if available, else it falls back to
# a bash loop with `date +%s.%N` (also with NO_HYPERFINE=1).
set -euo pipefail

cd "$(dirname "$0")/.."
RUNS=${RUNS:-5}
TMP=${TMPDIR:-/tmp}
ECA=target/release/eca
VARY=main_lens.position=81:200:1000
EIGHT=camera,center_x_mm,center_z_mm,sensor_z_mm,view_direction_deg,angle_of_view_deg,dof_near_z_mm,dof_far_z_mm

echo "== release build (not run in CI)"
# Two builds: with `--example`, cargo builds only the examples of the
# packages named, not the `eca` binary.
cargo build --release -p eca-cli
cargo build --release -p eca-io --example format_floor

names=(a_eca_full b_eca_8 c_numpy_full d_numpy_8 e1_eca_camera_only e2_eca_geometry_1col)
outs=("$TMP/eca_sweep.csv" "$TMP/eca_sweep8.csv" "$TMP/np_sweep.csv" "$TMP/np_sweep8.csv"
  "$TMP/eca_sweep_cam.csv" "$TMP/eca_sweep_vd.csv")
# What runs before each timed run (untimed): with FRESH=1, removing the output.
prepare() {
  if [[ "${FRESH:-0}" == 1 ]]; then echo "rm -f ${outs[$1]}"; else echo true; fi
}
cmds=(
  "$ECA sweep --preset bishop-focused --vary $VARY -o $TMP/eca_sweep.csv"
  "$ECA sweep --preset bishop-focused --vary $VARY --columns $EIGHT -o $TMP/eca_sweep8.csv"
  "python3 bench/numpy_sweep.py $TMP/np_sweep.csv"
  "python3 bench/numpy_sweep.py --eight $TMP/np_sweep8.csv"
  "$ECA sweep --preset bishop-focused --vary $VARY --columns camera -o $TMP/eca_sweep_cam.csv"
  "$ECA sweep --preset bishop-focused --vary $VARY --columns view_direction_deg -o $TMP/eca_sweep_vd.csv"
)

echo "== machine"
lscpu | grep -E '^Model name' || true
echo "nproc: $(nproc)"
echo "load before: $(uptime)"
if [[ "${FRESH:-0}" == 1 ]]; then
  echo "outputs: removed before each timed run (FRESH=1): every run writes a new file"
else
  echo "outputs: each run replaces the file of the run before"
fi

declare -A median minimum cpu
if [[ -z "${NO_HYPERFINE:-}" ]] && command -v hyperfine >/dev/null; then
  for i in "${!names[@]}"; do
    json=$TMP/cli_sweep_${names[$i]}.json
    hyperfine --warmup 1 --runs "$RUNS" --prepare "$(prepare "$i")" --export-json "$json" \
      -n "${names[$i]}" "${cmds[$i]}" >&2
    median[${names[$i]}]=$(jq '.results[0].median' "$json")
    minimum[${names[$i]}]=$(jq '.results[0].min' "$json")
    cpu[${names[$i]}]=$(jq '.results[0].user + .results[0].system' "$json")
    echo "load after ${names[$i]}: $(uptime)"
  done
else
  for i in "${!names[@]}"; do
    bash -c "${cmds[$i]}" >/dev/null # warm-up
    ts=()
    for _ in $(seq "$RUNS"); do
      bash -c "$(prepare "$i")"
      t0=$(date +%s.%N)
      bash -c "${cmds[$i]}" >/dev/null
      t1=$(date +%s.%N)
      ts+=("$(awk -v a="$t0" -v b="$t1" 'BEGIN {print b - a}')")
    done
    median[${names[$i]}]=$(printf '%s\n' "${ts[@]}" | sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}')
    minimum[${names[$i]}]=$(printf '%s\n' "${ts[@]}" | sort -g | head -n 1)
    cpu[${names[$i]}]=nan # not measured without hyperfine
    echo "load after ${names[$i]}: $(uptime)"
  done
fi

echo "== sizes"
wc -lc "$TMP"/eca_sweep.csv "$TMP"/eca_sweep8.csv "$TMP"/np_sweep.csv "$TMP"/np_sweep8.csv

echo "== $RUNS runs each: median and min wall time, mean CPU time (user + sys), s"
printf '%-22s %8s %8s %8s\n' command median min cpu
for n in "${names[@]}"; do
  printf '%-22s %8.3f %8.3f %8.3f\n' "$n" "${median[$n]}" "${minimum[$n]}" "${cpu[$n]}"
done

ratio() { awk -v x="$1" -v y="$2" 'BEGIN {printf "%.1f", x / y}'; }
echo "== ratios numpy / eca (target >= 20x): median wall, min wall, cpu"
echo "full:     $(ratio "${median[c_numpy_full]}" "${median[a_eca_full]}")x, $(ratio "${minimum[c_numpy_full]}" "${minimum[a_eca_full]}")x, $(ratio "${cpu[c_numpy_full]}" "${cpu[a_eca_full]}")x"
echo "8 column: $(ratio "${median[d_numpy_8]}" "${median[b_eca_8]}")x, $(ratio "${minimum[d_numpy_8]}" "${minimum[b_eca_8]}")x, $(ratio "${cpu[d_numpy_8]}" "${cpu[b_eca_8]}")x"
echo "== geometry vs formatting (median wall)"
echo "geometry (e2 - e1):      $(awk -v a="${median[e2_eca_geometry_1col]}" -v b="${median[e1_eca_camera_only]}" 'BEGIN {printf "%.3f s", a - b}')"
echo "rest of full (a - e2):   $(awk -v a="${median[a_eca_full]}" -v b="${median[e2_eca_geometry_1col]}" 'BEGIN {printf "%.3f s", a - b}')"

if [[ "${ROUNDS:-0}" -gt 0 ]]; then
  echo "== $ROUNDS interleaved rounds: wall and CPU (user + sys) s of a, c, b, d; ratios c/a, d/b"
  printf '%-5s %7s %7s %7s %7s %7s %7s %7s %7s %6s %6s %6s %6s  %s\n' round a_wall a_cpu c_wall c_cpu \
    b_wall b_cpu d_wall d_cpu c/a_w c/a_c d/b_w d/b_c load
  rounds=$TMP/cli_sweep_rounds.txt
  : >"$rounds"
  for r in $(seq "$ROUNDS"); do
    row=()
    for i in 0 2 1 3; do
      bash -c "$(prepare "$i")"
      /usr/bin/time -f '%e %U %S' -o "$TMP/cli_sweep_time.txt" bash -c "${cmds[$i]}" >/dev/null
      row+=("$(awk '{printf "%.3f %.3f", $1, $2 + $3}' "$TMP/cli_sweep_time.txt")")
    done
    echo "$r ${row[*]} $(cut -d' ' -f1 /proc/loadavg)" >>"$rounds"
  done
  # columns: round aw ac cw cc bw bc dw dc load
  awk '{printf "%-5s %7.3f %7.3f %7.3f %7.3f %7.3f %7.3f %7.3f %7.3f %6.1f %6.1f %6.1f %6.1f  %s\n",
        $1, $2, $3, $4, $5, $6, $7, $8, $9, $4 / $2, $5 / $3, $8 / $6, $9 / $7, $10}' "$rounds"
  med() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
  echo "median ratio, full:     wall $(awk '{print $4 / $2}' "$rounds" | med), cpu $(awk '{print $5 / $3}' "$rounds" | med)"
  echo "median ratio, 8 column: wall $(awk '{print $8 / $6}' "$rounds" | med), cpu $(awk '{print $9 / $7}' "$rounds" | med)"
fi

if [[ "${PERF:-0}" == 1 ]]; then
  for i in 0 1; do
    echo "== perf record of ${names[$i]} (software clock; the VM has no hardware counters)"
    bash -c "$(prepare "$i")"
    perf record -e cpu-clock -F 20000 -o "$TMP/eca_sweep.perf.data" -- ${cmds[$i]} 2>/dev/null
    perf report -i "$TMP/eca_sweep.perf.data" --sort dso,symbol --stdio 2>/dev/null \
      >"$TMP/eca_sweep.perf.txt" || true
    grep -E '^ +[0-9]' "$TMP/eca_sweep.perf.txt" | head -n 25 || true
    # Self time by kind: geometry = eca_core and libm (atan, atan2, floor, fma);
    # formatting = zmij, ryu, itoa, csv, the table writers (eca_io, eca_cli)
    # and memmove;
    # kernel = the write system calls and page cache.
    awk '/^ +[0-9.]+%/ {
           p = $1; sub("%", "", p); line = $0
           if (line ~ /eca_core::|libm|\] (floor|fma) |fma_with_fma/) g += p
           else if (line ~ /\[k\]/) k += p
           else if (line ~ /zmij|ryu::|itoa|csv|eca_io::|eca_cli::|memmove|memcpy/) f += p
           else o += p
         }
         END { printf "geometry %.1f %%, formatting %.1f %%, kernel %.1f %%, other %.1f %%\n", g, f, k, o }' \
      "$TMP/eca_sweep.perf.txt"
  done
fi

if [[ "${TRACE:-0}" == 1 ]]; then
  echo "== replacing the previous output (strace -T, s): eca's renameat, numpy's open with O_TRUNC"
  for _ in 1 2 3; do
    e=$(strace -f -T -e trace=rename,renameat,renameat2 ${cmds[0]} 2>&1 >/dev/null | grep -o '<[0-9.]*>' | tail -n 1)
    n=$(strace -f -T -e trace=openat ${cmds[2]} 2>&1 >/dev/null | grep 'np_sweep.csv.*O_TRUNC' | grep -o '<[0-9.]*>' | head -n 1)
    echo "eca renameat $e   numpy open $n"
  done
  echo "== eca, full table: to /dev/null, to a new file, replacing its previous output"
  vary=(sweep --preset bishop-focused --vary "$VARY")
  for _ in 1 2 3; do
    /usr/bin/time -f "/dev/null: %e s wall" "$ECA" "${vary[@]}" >/dev/null
    rm -f "$TMP/eca_sweep.csv"
    /usr/bin/time -f "new file:  %e s wall" "$ECA" "${vary[@]}" -o "$TMP/eca_sweep.csv"
    /usr/bin/time -f "replacing: %e s wall" "$ECA" "${vary[@]}" -o "$TMP/eca_sweep.csv"
  done
  echo "== a rename over the previous 76 MB file: the new file dirty, then flushed first (s)"
  python3 - "$TMP/eca_sweep.csv" "$TMP/cli_sweep_rename" <<'PY'
import os, sys, time
data = open(sys.argv[1], "rb").read()
dest, tmp = sys.argv[2] + ".csv", sys.argv[2] + ".tmp"
def write(path, flush):
    with open(path, "wb") as f:
        f.write(data)
        if flush:
            f.flush()
            os.fdatasync(f.fileno())
write(dest, False)
for _ in range(3):
    times = []
    for flush in (False, True):
        write(tmp, flush)
        t = time.perf_counter()
        os.rename(tmp, dest)
        times.append(time.perf_counter() - t)
    print("dirty %.3f   flushed %.3f" % tuple(times))
os.unlink(dest)
PY
fi

# The formatting and writing floor of the full table's bytes: formatting its
# numbers alone (one thread), and copying the file with dd.
echo "== formatting and writing floor of $TMP/eca_sweep.csv"
target/release/examples/format_floor "$TMP/eca_sweep.csv"
for i in 1 2 3; do
  /usr/bin/time -f "dd write: %e s wall, %S s sys" dd if="$TMP/eca_sweep.csv" of="$TMP/eca_sweep_copy.csv" bs=64k 2>&1 \
    | grep 'dd write'
done
rm -f "$TMP/eca_sweep_copy.csv"
