# satsim scenario "stereo_real" (issue 17, item 5): the closed loop with wheels flies a stereo pair
# of a REAL target on the real orbit (docs/stereo_closed_loop.md, "A real target").
#   target    Pico island, Azores: a WGS-84 strip centred at 38.47 N, 28.28 W (height 0), azimuth
#             108 deg (the island's long axis, Madalena -> Ponta da Ilha; 121 deg from the
#             ascending ground track, which heads 347 deg here), 45 km long; 450 lines of 100 m
#   orbit     realistic.yaml's sun-synchronous TLE (SGP4 -> GCRS), the same for the truth and the
#             planner (target_mode real reads orbit.source, orbit.tle_line1/2, epoch_utc and
#             earth.dut1_s from '/**'); epoch 6 min after the TLE epoch so the pass comes early:
#             the spacecraft crosses the equator northbound at t = -360 s and sees Pico ~4 min
#             later (t_n1 ~ 257 s, t_k2 ~ 289 s)
#   time      t = 0 at epoch_utc for the plan and the sim; the Earth rotation angle is the epoch's
#   control   wheel_track as stereo.yaml: three orthogonal wheels (0.1 N m, 1.5 N m s), 5 Hz, the
#             controller's lead-in (120 s) from orbital hold into the first image attitude and
#             lead-out (120 s) back; the run covers both (420 s)
#   sensors   without errors (the result is the wheels' and the law's; realistic.yaml has the
#             Table 2 errors)
#   world     realistic.yaml's models (IGRF-14, ERFA Sun, conical shadow, NRLMSIS at moderate
#             activity, faceted aerodynamic and solar torques), no spreads drawn
/**:
  ros__parameters:
    seed: 1
    epoch_utc: "2026-03-20T12:06:00Z"
    earth:
      rotation: true                          # rotation_angle_at_epoch_deg: GMST of the epoch
    trajectory:
      mode: table
      node_step_s: 10.0
    orbit:
      source: tle
      tle_line1: "1 99999U          26079.50000000  .00000000  00000-0  10000-4 0    02"
      tle_line2: "2 99999  98.0710 337.3985 0010000  90.0000 270.0000 14.67851461    02"
      mean_motion_deg_s: 0.0611605            # on-board mean elements: the TLE's mean motion
      inclination_deg: 98.0710
      raan_deg: 337.3985
    field:
      model: igrf14
    sun:
      model: erfa
    eclipse:
      model: conical
    atmosphere:
      model: nrlmsis
    space_weather:
      preset: moderate
    time:
      integration_step_s: 0.1
      control_period_s: 0.2                   # 5 Hz, as stereo.yaml
    run:
      duration_s: 420.0                       # lead-in from ~77 s, pair 257-289 s, lead-out to ~409 s
    wheels:
      configuration: orthogonal3
      spin_inertia_kg_m2: 2.4e-3              # 1.5 N m s at 6000 rpm
      max_torque_Nm: 0.1
      max_momentum_Nms: 1.5
      initial_momentum_Nms: [0.0]
dynamics:
  ros__parameters:
    initial:
      omega_deg_s: [0.0, 0.0611605, 0.0]      # orbital hold: omega = n Y0 (the TLE's mean motion)
      attitude_frame: orbital
      quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]
environment:
  ros__parameters:
    aerodynamic:
      model: facets
    solar:
      model: facets
controller:
  ros__parameters:
    mode: wheel_track
    wheel_track:
      bandwidth_rad_s: 1.0
      damping: 0.9
      integral_time_s: 60.0
      dump_gain_per_s: 0.002
recorder:
  ros__parameters:
    viewer:
      tf_period_s: 0.2
      marker_period_s: 1.0
stereo_planner:
  ros__parameters:
    target_mode: real
    strip_name: Pico
    strip_latitude_deg: 38.47
    strip_longitude_deg: -28.28
    strip_height_m: 0.0
    strip_azimuth_deg: 108.0
    strip_length_km: 45.0
    window_start_s: 0.0
    window_end_s: 0.0                         # 0: the run's end
    program_step_s: 1.0
