# The estimator's stance-foot trust from the commanded normal force (estimator.load_trust; off by default).
estimator: {load_trust: true}
