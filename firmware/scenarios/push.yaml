# Paper Fig. 3: two forward pushes of 2.5 m_r = 97.5 N for 0.1 s while walking, at CoM x of about 0.25 m and 0.85 m
# (with 0.2 m steps every 0.75 s from t = 1 s, the CoM passes those points at about t = 2.6 s and 4.9 s).
name: push
duration_s: 12
walk: {steps: 12, step_length_m: 0.2, step_width_m: 0.2, step_time_s: 0.75, start_s: 1.0}
pushes:
  - {at_s: 2.6, force_n: [97.5, 0, 0], duration_s: 0.1}
  - {at_s: 4.9, force_n: [97.5, 0, 0], duration_s: 0.1}
