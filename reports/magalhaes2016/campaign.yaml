# The eight simulations of Magalhaes, Ambrosio & Pombo (2016) Table 8: the simple and the
# detailed model of their light rail vehicle at 40, 50 and 60 km/h and with cruise control
# (the speed that minimises the non-compensated acceleration, seed 003 section 5), on a ~3 km
# mountainous track on slab. The paper's track is NOT published: tracks/mountain_3km.yaml is
# built from plausible data (README.md). Run it with  python reports/magalhaes2016/run_study.py
# (or  vtihomolog campaign reports/magalhaes2016/campaign.yaml). Format: docs/campaign_format.md.
name: magalhaes2016
description: >
  Seed 003 Table 8: simple and detailed LRV models at 40, 50, 60 km/h and cruise control on
  the 3 km mountainous track (plausible data, not the paper's track) on CRTS II slab track.
standard: "EN 14363:2005"
output: runs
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
  # whole track (the run function stops the leading wheelset 1 m before its end); output rate:
  # the run function's default (recorded in every run's metadata).
  # Time step 2.5e-4 s, 2.5 times the run function's default (session 9; 2e-4 s before): on
  # the R 150 m section the eight runs at 2.5e-4 s give the CVs of 2e-4 s within 3.7 % of the
  # limit (median 0.04 %; the largest in the detailed model's tangent carbody y*rms, which a
  # 5 N change of the Newton tolerance moves by 6.4 %), the simple model's within 1.0 %
  # (README "Time step of the study": campaign_slab_r150_dt25e4.yaml against
  # campaign_slab_r150_dt2e4.yaml, compare_tables.py). 2.5e-4 s divides the 5 ms output period
  # (20 steps); 3e-4 s would not (16.7) and is refused
  time_step: 2.5e-4
  options: {}
notes:
  - "seed 003 ran its track with measured irregularities; ours are generated (german_low 2-70 m, seed 2016 of the track file)"
  - "seed 003 drove the two wheelsets of the front bogie with simple drivers; the run function drives the vehicle's motor wheelsets"
  - "time step 2.5e-4 s: 2.5 times the default of the run function (step-size check on the R 150 m section, README)"
