# The wait's retreat on (off by default; README "the wait's retreat"): a wait that starts inside a moving obstacle's
# predicted sweep steps back out of it, starting mid-swing when the planner's reply turns unsafe.
wait: {retreat: true}
