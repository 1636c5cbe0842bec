# The step-in-place wait off (it is on by default; README "Obstacle campaign"): the stale-foothold scene and the
# former behaviour.
wait: {enabled: false}
