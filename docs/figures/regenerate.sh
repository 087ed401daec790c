#!/usr/bin/env bash
# Every figure under docs/figures, made again by the commands the docs give (about 35 minutes
# on 2 cores: the 64-sample uncertainty band about 27, the other groups about 6 together).
#   bash docs/figures/regenerate.sh            # all
#   bash docs/figures/regenerate.sh curves     # one group: curves modes mounting seismic band
# The results go to results/figures/; every study starts afresh (--overwrite), so a change of
# code or version never stops it.
set -euo pipefail
cd "$(dirname "$0")/../.."
DERAIL=${DERAIL:-.venv/bin/derail}
R=results/figures
F=docs/figures
K=data/records/kobe_kjma_rsn1106
mkdir -p "$R"
want() { [ -z "${GROUPS_WANTED:-}" ] || [[ " $GROUPS_WANTED " == *" $1 "* ]]; }
GROUPS_WANTED="$*"

if want curves; then
  $DERAIL limit-curve --quiet --overwrite -o $R/default
  cp $R/default/limit_curve.png $F/limit_curve_default.png
  $DERAIL limit-curve --quiet --overwrite --guard -o $R/guard --compare $R/default/limit_curve.h5
  cp $R/guard/limit_curve.png $F/limit_curve_guard.png
  $DERAIL limit-curve --quiet --overwrite --model 9dof -o $R/9dof
  $DERAIL limit-curve --quiet --overwrite --model 3dof -o $R/3dof
  $DERAIL limit-curve --quiet --overwrite --model 3dof --qp-limit 2 -o $R/3dof-qp2
  mkdir -p $R/models && cp $R/default/limit_curve.h5 $R/models/  # read back, not rerun
  $DERAIL limit-curve --quiet -o $R/models --compare $R/guard/limit_curve.h5 \
    --compare $R/9dof/limit_curve.h5 --compare $R/3dof/limit_curve.h5 \
    --compare $R/3dof-qp2/limit_curve.h5
  cp $R/models/limit_curve.png $F/limit_curve_models.png
fi
if want modes; then
  $DERAIL modes -o $R/modes --overwrite
  cp $R/modes/modes.png $F/modes_default.png
fi
if want mounting; then
  $DERAIL mounting --quiet -o $R/mounting
  for f in mounting_q_over_p_time mounting_q_over_p_displacement mounting_limit; do
    cp $R/mounting/$f.png $F/$f.png
  done
fi
if want seismic; then
  $DERAIL record-limit $K/RSN1106_KOBE_KJM000.AT2 --vertical $K/RSN1106_KOBE_KJM-UP.AT2 \
    -o $R/record-limit --overwrite
  cp $R/record-limit/record_limit.png $F/record_limit_kobe.png
  $DERAIL safety-diagram $K/RSN1106_KOBE_KJM000.AT2 --vertical $K/RSN1106_KOBE_KJM-UP.AT2 \
    -o $R/safety-diagram --overwrite
  cp $R/safety-diagram/safety_diagram.png $F/safety_diagram_kobe.png
  $DERAIL sensitivity --frequency 1.5 --parameter lateral_damper.damping \
    --parameter lateral_stopper.stiffness --parameter lateral_stopper.gap \
    --parameter car_body.cg_height --parameter car_body.roll_inertia --factors 0.5,1.5 \
    -o $R/sensitivity --overwrite
  cp $R/sensitivity/sensitivity.png $F/sensitivity_1p5hz.png
fi
if want band; then
  $DERAIL uncertainty --samples 64 --seed 1 --overwrite -o $R/uncertainty
  cp $R/uncertainty/uncertainty_band.png $F/uncertainty_band.png
  cp $R/uncertainty/uncertainty_fragility.png $F/uncertainty_fragility.png
fi
