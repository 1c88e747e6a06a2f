#!/bin/bash
S=$1
cd /tmp/select
export PYTHONPATH=/tmp/select
B=/work/main/.venv/bin/safegrasp
R=/work/main/runs/selppo/s$S
SG_SNAPSHOTS=150,160,170,180,190 $B train --algo ppo --seed $S --run-dir $R > /tmp/tr/selppo-$S.log 2>&1
$B eval $R --objects all held_out --episodes 50 > /tmp/tr/selppo-$S.eval 2>&1
/work/main/.venv/bin/python /tmp/tr/pick_snapshot.py $R > /tmp/tr/selppo-$S.select 2>&1
BEST=$(awk '/^best/{print $2}' /tmp/tr/selppo-$S.select)
if [ "$BEST" != "200" ]; then $B eval $R/snapshots/epoch-$BEST --objects all held_out --episodes 50 > /tmp/tr/selppo-$S.besteval 2>&1; fi
echo "$S $BEST $(date +%T)" >> /tmp/tr/selppo.done
