# Issue 23's adaptation bar: the airframe's CD0 stated 30 % low (0.0231) and 30 % high (0.0429)
# in the companion's configuration (the simulated albatross flies 0.033), the drag adaptation
# on (the preset) and off, both plants, smooth logistic W0 7.8, 300 s from the shipped start.
# Offline.
#   python -m sitl campaign cycle-polar --out out/campaign/cycle-polar
description: the model-based controller with its CD0 mis-stated by -30 % and +30 %, adaptation on and off
base: cycle
mode: offline
timeout_s: 1800
axes:
  - name: CD0
    values:
      - {label: "-30 %", set: {companion.config.airframe.CD0: 0.0231}}
      - {label: stated, set: {companion.config.airframe.CD0: 0.033}}
      - {label: "+30 %", set: {companion.config.airframe.CD0: 0.0429}}
  - name: adaptation
    values:
      - {label: "on", set: {companion.config.cycle.adaptation.enabled: true}}
      - {label: "off", set: {companion.config.cycle.adaptation.enabled: false}}
  - name: plant
    values:
      - {label: JSBSim, set: {plant: jsbsim}}
      - {label: point mass, set: {plant: point-mass}}
figures:
  - {x: CD0, y: adaptation, metric: sustained}
progress_every: 4
