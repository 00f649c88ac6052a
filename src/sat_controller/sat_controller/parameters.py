"""Parameter schema of the controller node."""
from sat_common.parameters import Param, ParameterSchema, length, non_negative, positive

CONTROLLER = ParameterSchema("controller", [
    Param("mode", "bdot", "control law: bdot (reference B-dot only), paper (the paper's law "
          "[A, eq. (14)-(15)] in three axes), auto (detumble -> acquire -> hold); with wheels "
          "(sat_controller.wheel_control): momentum_bias (pitch bias wheel + magnetorquers), "
          "wheel_track (three-axis wheels tracking /stereo/program or the orbital frame, "
          "magnetorquer dumping)",
          choices=("bdot", "paper", "auto", "momentum_bias", "wheel_track")),
    Param("bdot.gain_Am2_s_per_T", 1.0e7, "B-dot gain k (reference value)", "A m^2 s/T", positive),
    Param("dipole_limit_Am2", 10.0, "magnetorquer limit per axis [A, sec. 10.2]", "A m^2", positive),
    Param("saturation", "clip", "per-axis clipping, or scaling that keeps the direction",
          choices=("clip", "scale")),
    # auto: detumble
    Param("detumble.gain_Am2_s_per_T", 1.0e8, "B-dot gain of the detumble mode", "A m^2 s/T", positive),
    Param("detumble.exit_rate_deg_s", 1.0, "detumble -> acquire when |omega| stays below this",
          "deg/s", positive),
    Param("detumble.dwell_s", 60.0, "how long the exit condition must hold", "s", non_negative),
    Param("detumble.enter_rate_deg_s", 2.0, "acquire/hold -> detumble when |omega_rel| exceeds this",
          "deg/s", positive),
    Param("lqr.kind", "timevarying", "LQR gain: P(t) of the finite-horizon Riccati equation along "
          "the predicted field of the nominal orbit (timevarying), the orbit-periodic P(u) of the "
          "axial dipole [A, eq. (10)] (periodic), or the constant P of the orbit-averaged problem",
          choices=("timevarying", "periodic", "averaged")),
    Param("lqr.horizon_orbits", 3.0, "horizon beyond the end of the run of the timevarying design",
          "orbits", positive),
    # on-board models (issue 14 item 8; sat_controller/onboard.py, docs/environment_models.md)
    Param("onboard.orbit_model", "elements", "orbit the controller predicts the field along: the "
          "scenario's mean circular elements (elements, the papers'), or SGP4 of the on-board TLE "
          "in the GCRS (tle)", choices=("elements", "tle")),
    Param("onboard.tle_line1", "", "on-board TLE line 1 (tle; empty: the truth TLE orbit.tle_line1)"),
    Param("onboard.tle_line2", "", "on-board TLE line 2 (tle; empty: the truth TLE orbit.tle_line2)"),
    Param("onboard.field_model", "dipole", "field model the spacecraft carries: the scenario's "
          "analytic dipole (dipole, the papers'), or the IGRF-14 / WMM-2025 main field at the "
          "epoch-correct Earth-fixed position", choices=("dipole", "igrf14", "wmm2025")),
    Param("onboard.field_degree", 0, "truncation degree of the on-board igrf14/wmm2025 field "
          "(0 = the model's full degree: 13 / 12)", "",
          lambda v: None if float(v) == int(v) and 0 <= int(v) <= 13 else "must be an integer 0..13"),
    # auto: acquisition
    Param("acquire.law", "lqr_orbital", "acquisition law: the time-varying LQR of the acquisition "
          "weights evaluated in orbital axes (lqr_orbital), the same in body axes (lqr), or the "
          "capture PD on the rate relative to the orbital frame then the body-axes LQR pull-in (pd)",
          choices=("lqr_orbital", "pd", "lqr")),
    Param("acquire.stiffness_per_orbit_rate2", 1.5, "pd: capture stiffness kp = c n^2 J", "-", non_negative),
    Param("acquire.damping_per_orbit_rate", 2.0, "pd: capture damping kd = c n J", "-", non_negative),
    Param("acquire.capture_error_limit_deg", 90.0, "pd: attitude error clamp of the capture PD "
          "(the approach rate is then at most kp/kd times it)", "deg", positive),
    Param("acquire.pull_in_angle_deg", 20.0, "pd: capture -> LQR pull-in below this principal angle",
          "deg", positive),
    Param("acquire.pull_in_rate_deg_s", 0.03, "... and below this |omega_rel|", "deg/s", positive),
    Param("acquire.error_limit_deg", 10.0, "pd: attitude error clamp of the pull-in LQR", "deg",
          positive),
    Param("acquire.dipole_limit_Am2", 10.0, "dipole scale limit of the acquisition (direction kept)",
          "A m^2", positive),
    Param("acquire.lqr_angle_deg", 10.0, "Bryson angle scale of Q in acquisition", "deg", positive),
    Param("acquire.lqr_rate_deg_s", 0.05, "Bryson rate scale of Q in acquisition", "deg/s", positive),
    Param("acquire.lqr_dipole_Am2", 0.5, "Bryson dipole scale of R in acquisition", "A m^2", positive),
    Param("acquire.feed_forward_fraction", 1.0, "fraction of the disturbance estimate fed forward "
          "in acquisition", "-", non_negative),
    # auto: hold (time-varying LQR)
    Param("hold.lqr_angle_deg", 3.0, "Bryson angle scale of Q in hold", "deg", positive),
    Param("hold.lqr_rate_deg_s", 0.02, "Bryson rate scale of Q in hold", "deg/s", positive),
    Param("hold.lqr_dipole_Am2", 0.15, "Bryson dipole scale of R in hold", "A m^2", positive),
    Param("hold.feed_forward", "instantaneous", "how the hold feeds the disturbance estimate "
          "forward: the instantaneous perpendicular cancellation B x (-d) / |B|^2 "
          "(instantaneous), or the LQR preview (tracking) solution along the predicted field with "
          "the estimate held constant over the horizon (preview; lqr.kind timevarying only; "
          "worse in yaw under the physical model, docs/controller.md), or the LQR preview of the "
          "on-board model prediction of d(t) (Sun ephemeris, eclipse, density bulge, coefficients "
          "fitted to the estimate; model_preview, sat_controller.disturbance_model)",
          choices=("instantaneous", "preview", "model_preview")),
    Param("hold.model_preview_horizon_s", 6000.0, "model_preview: preview horizon of the adjoint",
          "s", positive),
    Param("hold.model_preview_period_s", 300.0, "model_preview: the prediction and the adjoint "
          "are recomputed at the multiples of this run time", "s", positive),
    Param("hold.model_preview_fit_tau_s", 12000.0, "model_preview: forgetting time of the "
          "least-squares fit of the estimate onto the model's regressors", "s", positive),
    Param("hold.model_preview_min_fit_s", 3000.0, "model_preview: hold data the fit needs before "
          "it is used (before: instantaneous feed-forward)", "s", non_negative),
    Param("hold.model_preview_before_fit", "instantaneous", "model_preview: the feed-forward "
          "of a run whose fit is not ready yet: the instantaneous cancellation, or the preview "
          "of the disturbance estimate held constant over the horizon (held_estimate)",
          choices=("instantaneous", "held_estimate")),
    Param("hold.model_preview_torques", "cannonball", "model_preview: the on-board torque model "
          "of the fit and the prediction: cannonball, a constant body torque modulated by the "
          "density bulge plus a solar torque linear in the Sun direction; facets, the aerodynamic "
          "torque per unit density and the solar torque of the plates geometry.facet_* at the "
          "measured attitude, their scales and the density profile fitted "
          "(sat_controller.disturbance_model, 'attitude-aware facets')",
          choices=("cannonball", "facets")),
    Param("hold.model_preview_attitude_feed_forward", True, "model_preview_torques facets: also "
          "feed forward, instantaneously, the attitude-dependent part of the modelled torques "
          "(their change from the hold attitude, e.g. the wings turned into the flow by a pitch "
          "error)"),
    Param("hold.enter_angle_deg", 5.0, "acquire -> hold when the principal angle stays below this",
          "deg", positive),
    Param("hold.enter_rate_deg_s", 0.01, "... and |omega_rel| stays below this", "deg/s", positive),
    Param("hold.dwell_s", 120.0, "how long the hold entry condition must hold", "s", non_negative),
    Param("hold.exit_angle_deg", 25.0, "hold -> acquire when the principal angle exceeds this",
          "deg", positive),
    Param("hold.exit_rate_deg_s", 0.1, "hold -> acquire when |omega_rel| exceeds this", "deg/s",
          positive),
    # disturbance estimate and body-magnetism compensation
    Param("estimator.tau_s", 600.0, "low-pass time constant of the disturbance-torque estimate",
          "s", positive),
    Param("estimator.feed_forward", True, "feed the disturbance estimate forward in hold"),
    Param("compensation.enabled", False, "subtract the estimated body magnetism m + K B [A, eq. (4)]"),
    Param("compensation.residual_dipole_Am2", [0.3, 0.3, 0.3], "estimated residual dipole m",
          "A m^2", length(3)),
    Param("compensation.induced_Am2_per_T",
          [7000.0, 700.0, 700.0, 700.0, 7000.0, 700.0, 700.0, 700.0, 7000.0],
          "estimated induced-magnetism matrix K, row-major", "A m^2/T", length(9)),
    # paper's law
    Param("paper.kp_Nm_per_rad", 4.9e-3, "Kp of the paper's law (SI)", "N m/rad", non_negative),
    Param("paper.kd_Nms_per_rad", 0.98, "Kd of the paper's law (SI)", "N m s/rad", non_negative),
    # wheel_track (sat_controller.wheel_control)
    Param("wheel_track.bandwidth_rad_s", 0.25, "natural frequency w_n of the attitude loop "
          "(Kp = w_n^2 J, Kd = 2 zeta w_n J)", "rad/s", positive),
    Param("wheel_track.damping", 0.9, "damping ratio zeta of the attitude loop", "-", positive),
    Param("wheel_track.integral_time_s", 0.0, "integral time T_i of the PID (0 = PD)", "s",
          non_negative),
    Param("wheel_track.feed_forward", True, "feed forward the program's rates and accelerations, "
          "gyroscopic, gravity-gradient and magnetorquer torques"),
    Param("wheel_track.dump_gain_per_s", 0.002, "momentum dumping gain k of m = -k (B x h) / |B|^2 "
          "(0 = off); off while imaging", "1/s", non_negative),
    Param("wheel_track.lead_in_s", 120.0, "duration of the slew from orbital hold into the "
          "program's first attitude", "s", positive),
    Param("wheel_track.settle_s", 60.0, "hold of the first attitude before the program starts",
          "s", non_negative),
    Param("wheel_track.lead_out_s", 120.0, "duration of the slew back to orbital hold after the "
          "program", "s", positive),
])

# the wheel modes' parameters (issue 7)
from .wheel_parameters import WHEEL_CONTROLLER  # noqa: E402
CONTROLLER = CONTROLLER.merged(WHEEL_CONTROLLER)

# the spacecraft's plates, for the on-board aerodynamic model (hold.model_preview_torques: facets): the same
# parameters as the environment's, which must agree with them (sat_sim.scenario)
from sat_dynamics.geometry import PARAMETER_KEYS as _FACET_KEYS  # noqa: E402
from sat_dynamics.parameters import ENVIRONMENT as _ENVIRONMENT  # noqa: E402
CONTROLLER = CONTROLLER.merged(ParameterSchema("controller", [q for q in _ENVIRONMENT.params
                                                               if q.name in _FACET_KEYS]))
