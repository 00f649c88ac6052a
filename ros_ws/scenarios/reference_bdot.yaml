# satsim scenario "reference_bdot": the Basilisk B-dot reference case
# (tests/data/basilisk_bdot_README.md): body axes aligned with ECI at t = 0, omega (4, 4, 2) deg/s,
# gravity gradient only, tilted IGRF-2020 dipole fixed in ECI (no Earth rotation), ideal
# magnetometer, B-dot k = 1e7 clipped per axis at 10 A m^2, RK4 0.1 s, 17,650 s.
/**:
  ros__parameters:
    seed: 0
    epoch_utc: "2020-01-01T00:00:00Z"
    earth:
      mu_m3_s2: 3.986004418e14
      rotation: false
      rotation_angle_at_epoch_deg: 0.0
    orbit:
      mean_motion_deg_s: 0.0612
      inclination_deg: 98.0
      raan_deg: 0.0
      argument_of_latitude_deg: 0.0
    field:
      model: igrf2020_dipole
    time:
      integration_step_s: 0.1
      control_period_s: 1.0
    run:
      duration_s: 17650.0
    plant:
      inertia_kg_m2: [14.151, 0.0, 0.0, 0.0, 15.200, 0.0, 0.0, 0.0, 12.454]
      inertia_spread_distribution: none
dynamics:
  ros__parameters:
    initial:
      omega_deg_s: [4.0, 4.0, 2.0]
      attitude_frame: eci
      quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]
    gravity_gradient: true
environment:
  ros__parameters:
    body_magnetism:
      enabled: false
    aerodynamic:
      enabled: false
    solar:
      enabled: false
controller:
  ros__parameters:
    mode: bdot
    bdot:
      gain_Am2_s_per_T: 1.0e7
    dipole_limit_Am2: 10.0
    saturation: clip
