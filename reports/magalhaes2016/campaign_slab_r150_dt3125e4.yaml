# The eight simulations of Magalhaes, Ambrosio & Pombo (2016) Table 8 (simple and detailed LRV
# at 40, 50, 60 km/h and cruise control) over the R 150 m curve section of mountain_3km only:
# carbody reference from s = 1300 m for 420 m (end of the tangent, the 50 m transition, the
# R 150 m / 110 mm curve, the exit transition, the tangent and the entry of the R 180 m
# transition), on the CRTS II slab track (flexible, implicit rail side).
# The same runs as campaign_slab_r150.yaml at a time step of 3.125e-4 s: how much the step changes
# the CVs of Table 12 (README section "Time step of the study").
# Run it with  python reports/magalhaes2016/run_study.py --campaign reports/magalhaes2016/campaign_slab_r150_dt3125e4.yaml
name: magalhaes2016_slab_r150_dt3125e4
description: >
  Seed 003 Table 8 on the R 150 m curve section (s = 1300-1720 m) of the 3 km mountainous track
  (plausible data, not the paper's track) on crts_ii track.
standard: "EN 14363:2005"
output: runs_slab_r150_dt3125e4
vehicles:
  - {vehicle: lrv_magalhaes2016, variants: [simple, detailed]}
tracks:
  - {track: mountain_3km, structures: [crts_ii]}
speeds: [40, 50, 60, cruise]
cruise:
  # the line limit of the track (60 km/h) is the upper bound; acceleration, deceleration and
  # the lowest speed are not given by the paper: the defaults are used and recorded as
  # unconfirmed assumptions of the campaign
  max_speed: 60
run:
  distance: 420
  # time step 3.125e-4 s (the default is 1e-4 s): the step-size check of the study (README)
  time_step: 3.125e-4
  options: {start: 1300}
notes:
  - "seed 003 ran its track with measured irregularities; ours are generated (german_low 2-70 m, seed 2016 of the track file)"
  - "seed 003 drove the two wheelsets of the front bogie with simple drivers; the run function drives the vehicle's motor wheelsets"
  - "a section of the track only: the CVs are not those of the whole line"
  - "time step 3.125e-4 s: 3.125 times the default of the run function"
