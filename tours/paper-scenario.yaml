# The paper's experiment (§5.2) as a tour: a 128 x 128 workspace (1 unit = 0.1 m), a target
# walk of about 302 steps, 3° angle steps, l_min / l0 / l_max = 12 / 20 / 60 units, alpha
# ±110° with alpha0 behind the target. `tourgen bench paper` runs it with the two weight
# sets of the paper's Figure 3; `tourgen plan tours/paper-scenario.yaml` plans it.
name: paper-scenario
model: paper-scenario.wrl
time_step: 0.1
layout:
  floor: 0
  cell: 0.1
  margin: 0    # the workspace is exactly the 128 x 128 walled square
guide:
  radius: 0.25
  speed: 1.6
  acceleration: 1.0
  turning_radius: 0.4
  turn_rate: 30
  start: {position: [1.5, 1.5], heading: -45}
  stops:
    - {position: [5.6, 7.2], dwell: 0.5, label: "Door"}
    - {position: [11.0, 9.0], dwell: 0.5, label: "South-east room"}
    - {position: [10.95, 3.25], dwell: 0.4, label: "North-east room"}
camera:
  height: 1.7
  look_at_height: 1.3
  radius: 0.1
  v_max: 2.0
  distance: {min: 1.2, neutral: 2.0, max: 6.0}
  angle: {range: 110, step: 3}
  start: {distance: 2.0, angle: 0}
preferences:
  - {from: 0, to: 1000, l0: 2.0, alpha0: 0, w: [1, 1, 1, 1]}
planner: best-first
