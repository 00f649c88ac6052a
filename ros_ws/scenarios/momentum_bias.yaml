# satsim scenario "momentum_bias" (issue 7; docs/wheels.md): the default scenario's spacecraft
# with a pitch momentum-bias wheel (body +y, h0 = 0.3 N m s, 10 mN m, 1 N m s limit, at rest at
# separation) and the momentum_bias controller: momentum servo (detumble, wheel spin-up and
# momentum management) + magnetic precession/nutation control of roll/yaw + wheel pitch PD,
# on three 10 A m^2 magnetorquers. Separation rates (4, 4, 2) deg/s, 4 orbits.
# Every disturbance of paper A (1)-(6) on, every Table 2 error drawn uniformly within its bound
# from the seed, white sensor noise on. Tilted IGRF-2020 dipole rotating with the Earth.
/**:
  ros__parameters:
    seed: 1
    epoch_utc: "2026-03-20T12:00:00Z"
    earth:
      rotation: true
      rotation_angle_at_epoch_deg: 358.0342   # GMST at the epoch (linear formula, 280.46061837 + 360.98564736629 d)
    orbit:
      mean_motion_deg_s: 0.0612               # paper A sec. 10.2 (r = 7043 km)
      inclination_deg: 98.0                   # A-10
      raan_deg: 0.0
      argument_of_latitude_deg: 0.0           # A-9: t = 0 at the ascending node
    field:
      model: igrf2020_dipole
    time:
      integration_step_s: 0.1
      control_period_s: 1.0
    run:
      orbits: 4.0
    plant:
      inertia_kg_m2: [14.151, 0.0, 0.0, 0.0, 15.200, 0.0, 0.0, 0.0, 12.454]
      inertia_spread_distribution: uniform    # Table 2 #6
    wheels:
      configuration: pitch_bias               # one wheel on body +y (sat_dynamics/wheels.py)
      spin_inertia_kg_m2: 2.0e-3
      max_torque_Nm: 0.01
      max_momentum_Nms: 1.0                   # 500 rad/s = 4800 rpm
      friction_viscous_Nm_s: 0.0
      initial_momentum_Nms: [0.0]
dynamics:
  ros__parameters:
    initial:
      omega_deg_s: [4.0, 4.0, 2.0]
      attitude_frame: orbital
      quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]
environment:
  ros__parameters:
    aerodynamic:
      model: constant                         # the paper's constant torques (Table 1, worst signs)
      spread_distribution: uniform            # Table 2 #7
    solar:
      model: constant
      spread_distribution: uniform            # Table 2 #8
sensors:
  ros__parameters:
    magnetometer:
      scale_error_distribution: uniform       # Table 2 #5
      noise_std_T: 5.0e-8
    gyro:
      bias_distribution: uniform              # Table 2 #4
      noise_std_deg_s: 1.0e-4
    attitude:
      error_distribution: uniform             # Table 2 #3
      noise_std_deg: 0.01
    orbit_knowledge:
      error_distribution: uniform             # Table 2 #1, #2
controller:
  ros__parameters:
    mode: momentum_bias                       # sat_controller.momentum_bias
    bias:
      momentum_Nms: 0.3                       # h0: sizing in docs/wheels.md
    dipole_limit_Am2: 10.0
    saturation: scale                         # keeps the torque direction
    compensation:
      enabled: true                           # residual + induced dipole of [A, eq. (4)] subtracted
