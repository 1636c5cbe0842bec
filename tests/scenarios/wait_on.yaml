# The step-in-place wait (off by default; README "Obstacle campaign").
wait: {enabled: true}
