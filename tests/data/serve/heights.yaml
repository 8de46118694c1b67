# A short tour of the camera-heights hall (models/hall-heights.wrl: 12 m, one stop) with four
# camera height levels, for tourgen serve's Shift-drag test in the browser (browser_test.py
# --heights). The preferred height is the neutral level, so the plan keeps one height and a
# drag's height change is the drag's own. v_max 3 m/s (the demo's 2) leaves room for a push in
# alpha while the camera follows the walking guide; one frame per time step (fps 10), so the
# frames show every executed step's height.
name: serve-heights
model: ../../../models/hall-heights.wrl
time_step: 0.1

layout:
  floor: auto
  cell: 0.1

guide:
  radius: 0.3
  height: 1.75
  speed: 1.5
  acceleration: 0.8
  turning_radius: 0.5
  turn_rate: 90
  start: {position: [-11, -6.17], heading: 0}
  stops:
    - {position: [1.125, -6.17], dwell: 3, label: "Aisle 1, x 1.1"}

camera:
  height: {min: 1.3, max: 2.5, step: 0.4, neutral: 1.7}
  vertical_speed: 4.0
  look_at_height: 1.3
  fov: 60
  radius: 0.2
  v_max: 3.0
  distance: {min: 1.0, neutral: 3.0, max: 7.0}
  angle: {range: 110, step: 3}
  start: {distance: 3.0, angle: 0}

preferences:
  - {from: 0, to: 1000, l0: 3, alpha0: 0, h0: 1.7, w: [1, 1, 1, 1, 1]}

planner: best-first

render:
  fps: 10
