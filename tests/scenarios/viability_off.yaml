# The DCM viability rule off (tests/scenarios/dcm_viability.yaml documents what this scene then does).
capture: {viability: false}
