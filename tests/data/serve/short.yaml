# A short tour of the demo factory (6 m, one stop) for tourgen serve's render test in the browser.
name: serve-short
model: ../../../models/factory.wrl
guide:
  start: {position: [0, 21], heading: 90}
  stops:
    - {position: [0, 15], label: Near}
render:
  fps: 15
