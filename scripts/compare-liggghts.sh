#!/usr/bin/env bash
# granclust against LIGGGHTS 3.8 on the VIP-Gran cell: same cell, pistons, insertion region,
# δt, protocol and material, several seeds per point; both codes' dumps / runs go through the
# same criteria (SPEC §2) and the agreement rule of docs/liggghts-compare.md is applied.
#
#   scripts/compare-liggghts.sh --dir DIR [--points N:A_MM:THETA_PI,...] [--seeds K]
#       [--transient P] [--periods P] [--shear-modulus PA|spec|derived] [--caging-every M] [--only liggghts|granclust]
#       [--liggghts-var NAME=VALUE]... [--liggghts-input FILE] [--liggghts-variant V]
#       [--granclust-physics FILE]
#       [--table]
#
#   --dir DIR            results (resumable: a finished run is a file DIR/<code>/<point>/...json,
#                        written to a temporary name and renamed; a killed batch re-run skips it)
#   --points             default 3738:2:1,1834:2:1,2595:5:1,4119:5:1 (N, A in mm, θ/π; run in this order)
#   --seeds K            seeds per point (default 5): LIGGGHTS takes the first K primes above
#                        10000 as its insertion seed, granclust its sweep replicas 0..K−1 of
#                        base seed 20261225 (different generators: a seed is a label, not a
#                        shared trajectory)
#   --transient, --periods   transient and analysed periods (default 20 + 20)
#   --caging-every M     Voronoi caging on every M-th analysed period, in both codes (default 2:
#                        10 of 20 periods, all 60 phases each)
#   --shear-modulus      granclust's G: `derived` (default) = Y/2(1+ν) = 1.923 MPa, LIGGGHTS's
#                        own derivation; `spec` = SPEC §1's 1 MPa; or a value in Pa
#   --only               run one code only (the table uses whatever results exist)
#   --liggghts-var       extra `-var NAME VALUE` for in.vipgran (e.g. dt for a time-step test)
#   --liggghts-input     another LIGGGHTS input instead of peers/liggghts/in.vipgran (a cause
#                        test); it must take the same variables
#   --liggghts-variant V[,V]  edits of the input for the cause tests of docs/liggghts-compare.md:
#                        limitforce   `limitForce on` in the pair style and every wall: Fn ≥ 0,
#                                     as SPEC §1 (LIGGGHTS's default lets the damping pull)
#                        one-triangle pistons of one triangle (piston-one-triangle.stl) whose
#                                     edges lie outside the cell: a flat plane with no mesh
#                                     edge in reach (the box grows to hold its vertices)
#   --granclust-dt S     granclust's δt in s (a time-step test; default: the auto δt, which the
#                        LIGGGHTS runs take too); 1/(900 S) must be an integer
#   --granclust-physics  TOML lines appended to granclust's [physics] table of each grid
#                        (e.g. `material = { ... }`)
#   --table              print the table of DIR and exit (no runs)
#
# Both codes use granclust's automatic δt (1/(900·201) s at A ≤ 5 mm, so that each of the 60
# frames of a period is an integer number of steps); LIGGGHTS dumps every frame of the
# analysed periods and `granclust analyze` places them on the phase grid. Run it pinned if the machine is shared,
# e.g. `taskset -c 1 nice -n 5 scripts/compare-liggghts.sh ...` (LIGGGHTS runs on 1 rank,
# granclust on 1 thread). Needs `liggghts` (apt-get install -y liggghts) and python3. It builds
# granclust first, unless GRANCLUST_BIN names a binary to use (one binary for a whole batch
# while the sources change).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$ROOT/target}

die() { echo "compare-liggghts: $*" >&2; exit 2; }

DIR="" POINTS="3738:2:1,1834:2:1,2595:5:1,4119:5:1" SEEDS=5 TRANSIENT=20 PERIODS=20
SHEAR=derived CAGE=2 ONLY="" TABLE=0 LINPUT="$ROOT/peers/liggghts/in.vipgran" GPHYS="" LVARS=() LVARIANT="" GDT=auto
while [ $# -gt 0 ]; do
  case "$1" in
    --dir) DIR=${2:?}; shift 2 ;;
    --points) POINTS=${2:?}; shift 2 ;;
    --seeds) SEEDS=${2:?}; shift 2 ;;
    --transient) TRANSIENT=${2:?}; shift 2 ;;
    --periods) PERIODS=${2:?}; shift 2 ;;
    --shear-modulus) SHEAR=${2:?}; shift 2 ;;
    --only) ONLY=${2:?}; shift 2 ;;
    --caging-every) CAGE=${2:?}; shift 2 ;;
    --liggghts-var) LVARS+=("${2:?}"); shift 2 ;;
    --liggghts-input) LINPUT=${2:?}; shift 2 ;;
    --liggghts-variant) LVARIANT=${2:?}; shift 2 ;;
    --granclust-physics) GPHYS=${2:?}; shift 2 ;;
    --granclust-dt) GDT=${2:?}; shift 2 ;;
    --table) TABLE=1; shift ;;
    -h|--help) sed -n '2,47p' "$0"; exit 0 ;;
    *) die "unknown argument '$1': see --help" ;;
  esac
done
[ -n "$DIR" ] || die "--dir is required: the folder for the results, e.g. --dir runs/compare"
int_ge() { [[ "$2" =~ ^[0-9]+$ ]] && [ "$2" -ge "$3" ] || die "$1 = '$2': give an integer ≥ $3"; }
int_ge --seeds "$SEEDS" 2
int_ge --transient "$TRANSIENT" 0
int_ge --periods "$PERIODS" 1
int_ge --caging-every "$CAGE" 1
case "$ONLY" in ""|liggghts|granclust) ;; *) die "--only = '$ONLY': give liggghts or granclust" ;; esac
case "$SHEAR" in
  derived) G=$(python3 -c 'print(repr(5e6 / (2 * (1 + 0.3))))') ;;
  spec) G=1e6 ;;
  *) python3 -c 'import sys; v = float(sys.argv[1]); sys.exit(0 if v > 0 and v < 1e12 else 1)' "$SHEAR" 2>/dev/null \
       || die "--shear-modulus = '$SHEAR': give derived, spec or a value in Pa, e.g. 1.923e6"
     G=$SHEAR ;;
esac
[ -f "$LINPUT" ] || die "--liggghts-input = '$LINPUT': no such file (default peers/liggghts/in.vipgran)"
[ -z "$GPHYS" ] || [ -f "$GPHYS" ] || die "--granclust-physics = '$GPHYS': no such file"
if [ "$GDT" != auto ]; then
  python3 -c 'import sys; d = float(sys.argv[1]); k = 1 / (900 * d); sys.exit(0 if d > 0 and abs(k - round(k)) < 1e-6 else 1)' "$GDT" 2>/dev/null \
    || die "--granclust-dt = '$GDT': give a δt in s with 1/(900 δt) an integer, e.g. $(python3 -c 'print(repr(1 / (900 * 402)))') (half the auto δt)"
fi
for v in "${LVARS[@]+"${LVARS[@]}"}"; do
  [[ "$v" =~ ^[A-Za-z_][A-Za-z0-9_]*=[^[:space:]]+$ ]] || die "--liggghts-var '$v': give NAME=VALUE, e.g. dt=2.7e-6"
done
IFS=, read -r -a VARIANTS <<< "$LVARIANT"
for v in "${VARIANTS[@]+"${VARIANTS[@]}"}"; do
  case "$v" in limitforce|one-triangle) ;; *) die "--liggghts-variant '$v': give limitforce and/or one-triangle, comma-separated" ;; esac
done
IFS=, read -r -a PTS <<< "$POINTS"
for p in "${PTS[@]}"; do
  python3 - "$p" 2>/dev/null <<'PY' || die "--points entry '$p': give N:A_MM:THETA_PI with 1 ≤ N, 0 < A ≤ 5.3 mm, 0 ≤ θ/π ≤ 1, e.g. 3738:2:1"
import sys
n, a, t = sys.argv[1].split(":")
assert int(n) >= 1 and 0 < float(a) <= 5.3 and 0 <= float(t) <= 1
PY
done

GC="${GRANCLUST_BIN:-$CARGO_TARGET_DIR/release/granclust}"
if [ "$TABLE" = 0 ]; then
  command -v liggghts >/dev/null || [ "$ONLY" = granclust ] || die "liggghts not found: apt-get install -y liggghts"
  if [ -n "${GRANCLUST_BIN:-}" ]; then
    [ -x "$GRANCLUST_BIN" ] || die "GRANCLUST_BIN = '$GRANCLUST_BIN': not an executable granclust"
  else
    cargo build --release -q -p granclust --manifest-path "$ROOT/Cargo.toml"
  fi
  mkdir -p "$DIR"
fi
[ -d "$DIR" ] || die "--dir = '$DIR': no such folder (nothing to tabulate)"
DIR=$(cd "$DIR" && pwd)
VERSION=$("$GC" --version | head -1)
FRAME_STEPS=201                       # steps per frame of the auto δt at A ≤ 5.3 mm (checked below)
DT=$(python3 -c "print(repr(1 / (15 * 60 * $FRAME_STEPS)))")
LSEEDS=$(python3 - "$SEEDS" <<'PY'
import sys
k, out, n = int(sys.argv[1]), [], 10001
while len(out) < k:
    if all(n % d for d in range(2, int(n ** 0.5) + 1)):
        out.append(n)
    n += 2
print(" ".join(map(str, out)))
PY
)

run_granclust() {  # N A THETA_PI TAG
  local d="$DIR/granclust/$4"
  mkdir -p "$d"
  if [ ! -f "$d/plan.json" ]; then
    { echo "name = \"compare-$4\""
      echo "[axes]"; echo "n_particles = [$1]"; echo "amplitude_mm = [$2]"; echo "phase_shift_pi = [$3]"
      echo "[protocol]"; if [ "$GDT" = auto ]; then echo 'dt_s = "auto"'; else echo "dt_s = $GDT"; fi; echo "periods = $((TRANSIENT + PERIODS))"
      echo "transient = $TRANSIENT"; echo "frames_per_period = 60"; echo "caging_every = $CAGE"
      echo "[physics]"; echo "frequency_hz = 15.0"; echo "max_overlap_fraction = 0.25"
      if [ -n "$GPHYS" ]; then cat "$GPHYS"; else echo "material = { shear_modulus = $G }"; fi
      echo "[seeds]"; echo "base = 20261225"; echo "per_point = $SEEDS"
    } > "$d/grid.toml"
    "$GC" sweep plan --grid "$d/grid.toml" --dir "$d" >/dev/null
  fi
  "$GC" sweep run --dir "$d" --jobs 1 --threads 1 --no-progress
}

run_liggghts() {  # N A THETA_PI TAG SEED
  local d="$DIR/liggghts/$4" out="$DIR/liggghts/$4/seed$5.json"
  [ -f "$out" ] && return 0
  local w="$d/work-$5"
  rm -rf "$w"; mkdir -p "$w"
  cp "$LINPUT" "$w/in.vipgran"; cp "$ROOT/peers/liggghts/"piston*.stl "$w/"
  for v in "${VARIANTS[@]+"${VARIANTS[@]}"}"; do
    case "$v" in
      limitforce) sed -i -e 's/^\(pair_style gran model hertz tangential history\)$/\1 limitForce on/' \
                         -e 's/^\(fix [A-Za-z0-9]* all wall\/gran .*\)$/\1 limitForce on/' "$w/in.vipgran"
                  [ "$(grep -c 'limitForce on' "$w/in.vipgran")" = 6 ] \
                    || die "--liggghts-variant limitforce: expected 6 contact models in $LINPUT" ;;
      one-triangle) sed -i -e 's/file piston\.stl/file piston-one-triangle.stl/' \
                           -e 's/^\(region *box block -0.0265 0.0265\) -0.0160 0.0160 -0.0160 0.0160/\1 -0.0160 0.0510 -0.0160 0.0510/' "$w/in.vipgran"
                    [ "$(grep -c 'piston-one-triangle.stl\|0.0510 -0.0160 0.0510' "$w/in.vipgran")" = 3 ] \
                      || die "--liggghts-variant one-triangle: expected 2 piston meshes and the box in $LINPUT" ;;
    esac
  done
  local vars=(-var N "$1" -var A "$(python3 -c "print($2 * 1e-3)")" -var theta "PI*$3" -var dt "$DT"
              -var ntransper "$TRANSIENT" -var nper "$PERIODS" -var dumpevery "$FRAME_STEPS"
              -var seed "$5" -var tag run)
  for v in "${LVARS[@]+"${LVARS[@]}"}"; do vars+=(-var "${v%%=*}" "${v#*=}"); done
  local t0=$SECONDS
  ( cd "$w" && liggghts -in in.vipgran "${vars[@]}" > log.txt 2>&1 ) \
    || { tail -20 "$w/log.txt" >&2; echo "compare-liggghts: LIGGGHTS failed, log in $w/log.txt" >&2; return 1; }
  local dtl last
  dtl=$(sed -n 's/^VIPGRAN: .* dt=\([^ ]*\) .*/\1/p' "$w/log.txt")
  # The dump run writes its last step too (t = transient + periods), a frame of a period past
  # the analysed window: dropped, so that both codes average the same 60 × PERIODS frames.
  last=$(sed -n 's/^VIPGRAN: .* ntsteps=\([0-9]*\) .* nsteps=\([0-9]*\)$/\1 \2/p' "$w/log.txt" | awk '{print $1 + $2}')
  [ -f "$w/run.dump.$last" ] || die "no dump of the last step $last in $w: the protocol of in.vipgran changed?"
  rm -f "$w/run.dump.$last"
  "$GC" analyze "$w/run.dump.*" --amplitude-mm "$2" --phase-pi "$3" --timestep "$dtl" \
      --transient-periods "$TRANSIENT" --caging-every "$CAGE" --out "$w/analyze.json" > "$w/analyze.txt"
  python3 - "$w" "$out" "$5" "$((SECONDS - t0))" "$LINPUT" "${vars[*]}" "$LVARIANT" <<'PY'
import hashlib, json, os, re, sys
w, out, seed, wall, inp, cmd, variant = sys.argv[1:]
rec = json.load(open(f"{w}/analyze.json"))
log = open(f"{w}/log.txt").read()
ver = re.search(r"LIGGGHTS \(Version ([^)]*)\)", log)
atoms = re.findall(r"Loop time of [0-9.eE+-]+ on \d+ procs for \d+ steps with (\d+) atoms", log)
rec.update(code="liggghts", seed=int(seed), liggghts_version=ver[1] if ver else "unknown",
           liggghts_input=os.path.basename(inp), liggghts_variant=variant,
           liggghts_input_sha256=hashlib.sha256(open(inp, "rb").read()).hexdigest(),
           liggghts_vars=cmd, atoms_at_end=int(atoms[-1]) if atoms else None,
           wall_seconds=float(wall))
rec.pop("files", None)                      # the dump file names: gone with the work folder
tmp = out + ".tmp"
with open(tmp, "w") as f:
    json.dump(rec, f)
os.replace(tmp, out)
PY
  rm -rf "$w"
}

if [ "$TABLE" = 0 ]; then
  echo "$(date -u +%FT%TZ) granclust $VERSION; δt = $DT s; G(granclust) = $G Pa; LIGGGHTS seeds $LSEEDS"
  for p in "${PTS[@]}"; do
    IFS=: read -r n a t <<< "$p"
    tag="N${n}_A${a}_T${t}"
    if [ "$ONLY" != liggghts ]; then
      run_granclust "$n" "$a" "$t" "$tag"
    fi
    if [ "$ONLY" != liggghts ] && [ "$GDT" = auto ]; then
      got=$(python3 -c 'import json,sys,glob; print(sorted({json.load(open(f))["record"]["dt"] for f in glob.glob(sys.argv[1]+"/points/*.json") if not f.endswith("error.json")}))' "$DIR/granclust/$tag")
      python3 -c 'import sys; a = eval(sys.argv[1]); sys.exit(0 if all(abs(x - float(sys.argv[2])) < 1e-15 for x in a) else 1)' "$got" "$DT" \
        || die "granclust's auto δt at $p is $got, not the $DT s the LIGGGHTS runs take: this script assumes 201 steps per frame"
    fi
    if [ "$ONLY" != granclust ]; then
      for s in $LSEEDS; do
        run_liggghts "$n" "$a" "$t" "$tag" "$s"
        echo "$(date -u +%FT%TZ) LIGGGHTS $tag seed $s done"
      done
    fi
  done
fi

python3 "$ROOT/scripts/compare_table.py" "$DIR" "${PTS[@]}"
