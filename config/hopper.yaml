# Parameters of the hopper suite, ROS 2 params-file format (ros2 run ... --ros-args --params-file).
# Defaults are the paper's (Tables 1 and 3); every node reads the groups it needs from '/**'.
# The offline tools (hopper sim, hopper analyze --compare-offline) read the same file.
/**:
  ros__parameters:
    timing:
      control_rate_hz: 1000.0       # controller sampling rate
      command_delay_samples: 0      # 0: lockstep (plant waits for the command); realtime >= 1
    scenario:
      name: hop                     # hop (Eq. 26) | drop | ball (Section 3)
      drop_height: 0.08             # drop: initial toe height (m)
      g: 9.81
    sim:
      substeps: 4                   # physics sub-steps per control period
      duration: 5.0                 # simulated seconds of a run
    robot:                          # Table 1
      m_b: 1.3
      m_t: 1.0
      k_g: 10000.0
      r_g: 40.0
      l_b: 0.5
      z_bus: 1.5
      z_bls: 0.2
      z_tus: 1.3
      max_motor_force: 5000.0       # not in the paper: motor saturation
      contact_law: paper            # paper (damper may pull) | unilateral
    ball:                           # Section 3
      m: 1.0
      k: 1000000.0
      b: 60.0
      h: 1.0
      contact_law: paper
    controller:
      mode: paper                   # paper (Eq. 25, literal) | alpha_fixed | force_limit
      alpha_fixed: 1.0
    impedance:                      # Table 3
      mu_h: 4.0
      r_c: 100.0
      m_c: 0.001
      k_c: 2000.0
    alpha:                          # Table 3, Eq. 25
      f_lim: 60.0
      k_ini: 0.0
      k_gp: 0.0004
      k_gi: 0.0002
      integrator: reset             # reset | hold | continuous (paper is silent)
      clamp: true
    reference:                      # Eq. 26-27
      amplitude: 0.2                # A (not in the paper): touchdown at 4 pi A = 2.5 m/s
      frequency_hz: 1.0
    force_limit:                    # controller.mode force_limit (not in the paper; F_lim is alpha.f_lim)
      admittance_gain: 0.02         # k_f: reference flow per N of force error (m/s/N)
      admittance_integral_gain: 3.0 # k_i: per N s of integrated force error
      yield_ratio: 0.5              # beta: share of the toe velocity the reference follows
      contact_force_n: 1.0          # force-sensor reading that counts as touchdown (N)
    node:                           # the ROS 2 nodes (hopper launch / ros2 run)
      mode: lockstep                # lockstep (plant owns time, deterministic) | realtime (wall timers)
      command_timeout: 0.02         # realtime watchdog (s): stale command -> 0 N motor force
      backend: sim                  # robot interface behind the plant node
      min_subscribers: 1            # lockstep: start once each state topic has this many subscribers
      resend_period: 0.2            # lockstep: re-publish sample k after this long without its command
      command_source: impedance_controller  # the node (plant's namespace) whose motor commands are applied
      run_id: ""                    # identity of the run (hopper launch sets one); "": not checked
    safety:                         # enforced by the plant node for every robot backend
      max_motor_force: 5000.0       # every command is clamped to +/- this (N) before the backend sees it
    bag:                            # the recorder (hopper bag record / ros2 run hopper_sim recorder)
      storage: mcap                 # mcap (Foxglove, PlotJuggler) | sqlite3
      topics: ""                    # comma-separated contract topics (e.g. "toe/force,motor/force_command"); "": all
      topics_regex: ""              # record only resolved names matching this regex; "": no filter
      flush_period: 0.5             # s between flushes; a SIGKILL loses at most this much (hopper bag repair)
      output: ""                    # bag directory; "": bags/hopper_<UTC timestamp>
