# [ops] Lockstep operator commands (hal::ScriptedOperatorLink): stand, a goal walk, then a second walk stopped
# mid-way, the heartbeat lost during a third walk, an e-stop. Checked by check_ops_lockstep.py.
name: ops_commands
duration_s: 22
commands:
  - {at_s: 2.0, goal: [1.0, 0.2, 0.2]}
  - {at_s: 9.0, velocity: [0.2, 0.0, 0.0]}
  - {at_s: 11.0, stop: true}
  - {at_s: 14.0, velocity: [0.2, 0.0, 0.0]}
  - {at_s: 15.0, link: lost}
  - {at_s: 19.0, link: restored}
  - {at_s: 21.0, estop: true}
