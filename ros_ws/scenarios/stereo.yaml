# satsim scenario "stereo": paper B's imaging pass (h = 650 km, i = 98 deg, the pass starting at
# argument of latitude u = 60 deg at t = 0) with the stereo planner publishing the program of the
# Fig. 3-5 case (strip centre latitude 45 deg, offset p = 200 km, length 550 km, 70 deg in 45 s).
# The magnetorquer controller does not track the program yet (a later issue); the program and
# timeline are recorded in the bag.
/**:
  ros__parameters:
    seed: 1
    epoch_utc: "2026-06-21T00:00:00Z"
    earth:
      rotation: true
      rotation_angle_at_epoch_deg: 269.2065 # GMST at the epoch (linear formula)
    orbit:
      altitude_m: 650000.0                  # paper B
      inclination_deg: 98.0
      raan_deg: 0.0
      argument_of_latitude_deg: 60.0        # paper B start phase
    field:
      model: igrf2020_dipole
    run:
      duration_s: 1500.0                    # covers the pass (t_k2 = 1304 s)
dynamics:
  ros__parameters:
    initial:
      omega_deg_s: [0.0, 0.0, 0.0]
      attitude_frame: orbital
stereo_planner:
  ros__parameters:
    target_latitude_deg: 45.0
    cross_track_offset_km: 200.0
    strip_length_km: 550.0
    ascending_node_time_s: 0.0              # plan t = 0 = sim t = 0 (u = 60 deg there)
    altitude_km: 650.0
    inclination_deg: 98.0
    start_argument_of_latitude_deg: 60.0
    earth_rotation: true
    method: exact
    program_step_s: 1.0
