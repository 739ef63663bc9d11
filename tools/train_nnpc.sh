#!/usr/bin/env bash
# Trains the three NNPC networks of the PH-LDR (seed 000 §4.2, §5) on emulator data and writes
# them to diagrams/seeds/data/nnpc_axis{1,2,3}.yaml, where ph_ldr_star.yaml and ph_ldr_helix.yaml
# include them. Rerunnable and deterministic (seeded emulator, seeded split and initial weights).
#   1. diagrams/seeds/ph_ldr_excitation.yaml (fuzzy-PID + the linear pre-compensation of eq 31 on
#      a pseudo-random multi-sine) runs at 24, 25, 26, 27, 28 degC (seed 000 §5: data "between
#      24 and 28 degC, with an interval of one degree").
#      At each temperature the eq (31) pre-compensation is fine-tuned first (seed 000 §4.2: "when
#      the parameters are fine-tuned, the pre-compensation control in Equation (31) is
#      effective"): K1 and Vo are scaled on a 3 x 3 grid and the pair with the smallest RMS e_3D
#      on the excitation is kept.
#   2. Per axis, every 5th scan after the 3 s fade-in gives a sample [temperature degC (measured),
#      dTarget (eq 27), d2Target (eq 30)] -> V_PC(t) of the fine-tuned eq (31) at that
#      temperature: the network merges the five tuned pre-compensators into one function of
#      temperature, as §4.2 and §5 describe ("RMSE between the target value of V_PC(t) and the
#      estimated value V_NNPC(t)"). (Training on the total applied voltage instead was tried: the
#      PID's share makes the target noisy, RMSE 0.18 V, and e_3D on the star grew to 7.9 mm.)
#   3. `plcrt nn train --layers 3,10,1 --split 0.5` (Fig. 6: 3-10-1, tansig; Levenberg-Marquardt,
#      half of the samples for training and half for testing, early stopping on the test error).
# Usage: bash tools/train_nnpc.sh [OUTDIR]   (default: diagrams/seeds/data; work files in
# $PLCRT_NNPC_WORK, default out/nnpc/)
set -euo pipefail
cd "$(dirname "$0")/.."
PLCRT=${PLCRT:-./build/tools/plcrt}
OUT=${1:-diagrams/seeds/data}
WORK=${PLCRT_NNPC_WORK:-out/nnpc}
mkdir -p "$WORK" "$OUT"
DIAGRAM=diagrams/seeds/ph_ldr_excitation.yaml
# The eq (31) defaults of the axis subsystem (diagrams/seeds/data/ph_ldr_axis.yaml).
K1=$(awk '/^  k1:/ {print $2}' diagrams/seeds/data/ph_ldr_axis.yaml)
VOF=$(awk '/^  vo_f:/ {print $2}' diagrams/seeds/data/ph_ldr_axis.yaml)
lin_sets() {  # $1 = K1 scale, $2 = Vo scale
  local k1 vo a
  k1=$(awk -v k="$K1" -v s="$1" 'BEGIN {printf "%.6g", k * s}')
  vo=$(awk -v v="$VOF" -v s="$2" 'BEGIN {printf "%.6g", (v - 5) * s}')
  for a in 1 2 3; do
    printf -- '--set ax%s/linpc.k1_f=%s --set ax%s/linpc.k1_n=%s ' "$a" "$k1" "$a" "$k1"
    printf -- '--set ax%s/linpc.vo_f=%s --set ax%s/linpc.vo_n=%s ' "$a" "$(awk -v v="$vo" 'BEGIN {print 5 + v}')" \
      "$a" "$(awk -v v="$vo" 'BEGIN {print 5 - v}')"
  done
}
for T in 24 25 26 27 28; do
  best=""
  for ks in 0.9 1 1.1; do
    for vs in 0.7 1 1.3; do
      # shellcheck disable=SC2046
      "$PLCRT" sim "$DIAGRAM" -q --set "robot.temperature=$T degC" --set "robot.seed=$T" $(lin_sets "$ks" "$vs") \
        --metrics-json "$WORK/tune.json"
      rms=$(sed -n 's/.*"e3d_rms": *\([0-9.eE+-]*\).*/\1/p' "$WORK/tune.json")
      if [ -z "$best" ] || awk -v a="$rms" -v b="$best" 'BEGIN {exit !(a < b)}'; then best=$rms; bk=$ks; bv=$vs; fi
    done
  done
  echo "$T degC: eq (31) tuned with K1 x $bk, Vo x $bv (RMS e3D $best m)"
  # shellcheck disable=SC2046
  "$PLCRT" sim "$DIAGRAM" -q --set "robot.temperature=$T degC" --set "robot.seed=$T" $(lin_sets "$bk" "$bv") \
    --trace "$WORK/run_$T.csv" \
    --signals temp_c.y,dt_.y1,d2t_.y1,ax1.v_pc,dt_.y2,d2t_.y2,ax2.v_pc,dt_.y3,d2t_.y3,ax3.v_pc \
    --metrics-json "$WORK/run_$T.json"
done
for i in 1 2 3; do
  data="$WORK/axis$i.csv"
  echo "temperature_degC,dtarget_m,d2target_m_per_s,v_pc_V" > "$data"
  for T in 24 25 26 27 28; do
    # columns: t, temp, (dT, d2T, v) x 3 axes; keep t >= 3 s, every 5th scan
    awk -F, -v i="$i" 'NR > 1 && $1 >= 3 && (NR % 5) == 0 {
      c = 3 + 3 * (i - 1); print $2 "," $c "," $(c + 1) "," $(c + 2) }' "$WORK/run_$T.csv" >> "$data"
  done
  echo "axis $i: $(($(wc -l < "$data") - 1)) samples"
  "$PLCRT" nn train "$data" --layers 3,10,1 --split 0.5 --seed "$i" --epochs 300 \
    --predictions "$WORK/axis${i}_pred.csv" -o "$OUT/nnpc_axis$i.yaml"
done
