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
      preflight: refuse             # stability pre-flight at start: refuse | warn | off
      preflight_m_t: 1.0            # masses the pre-flight assumes (Table 1)
      preflight_m_b: 1.3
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
      mode: lockstep                # lockstep (plant owns time, deterministic) | realtime (wall-clock loop)
      composition: in_process       # in_process: plant+reference+controller in one process (1 kHz) | separate
      command_timeout: 0.02         # realtime watchdog (s): stale command -> 0 N motor force
      backend: sim                  # robot interface behind the plant node
      min_subscribers: 1            # start once each state topic has this many subscribers (controller + recorders)
      resend_period: 0.2            # lockstep: re-publish sample k after this long without its command
      command_source: impedance_controller  # the node (plant's namespace) whose motor commands are applied
      run_id: ""                    # identity of the run (hopper launch sets one); "": not checked
      autostart: true               # plant: configure + activate at start; false: wait for ros2 lifecycle set
    safety:                         # enforced by the plant node for every robot backend
      max_motor_force: 5000.0       # every command is clamped to +/- this (N) before the backend sees it
      rate_guard: warn              # realtime, fewer distinct commands/s than min_command_share of the rate: stop | warn | off
      min_command_share: 0.75       # of timing.control_rate_hz (1 kHz: 750 Hz; the pre-flight's minimum is 737 Hz)
      rate_window: 0.1              # s of robot time the command rate is measured over
    bag:                            # the recorder (hopper bag record / ros2 run hopper_sim recorder)
      storage: mcap                 # mcap (Foxglove, PlotJuggler) | sqlite3
      topics: ""                    # comma-separated contract topics (e.g. "toe/force,motor/force_command"); "": all
      topics_regex: ""              # record only resolved names matching this regex; "": no filter
      flush_period: 0.5             # s between flushes; a SIGKILL loses at most this much (hopper bag repair)
      output: ""                    # bag directory; "": bags/hopper_<UTC timestamp>
      truth: ""                     # emulator truth npz added at close as truth/* topics (hopper launch --emulate)
    hardware:                       # node.backend hopper_hw: the real robot's board (docs/protocol.md)
      transport: serial             # serial (port, baud) | udp (address, udp_port)
      port: /dev/ttyUSB0            # serial port (hopper emulate prints a pty path to use instead)
      baud: 921600
      address: 127.0.0.1            # udp: the board's IP address
      udp_port: 7400
      connect_timeout: 1.0          # s to wait for the board's first frame (configure, activate)
      read_timeout: 0.02            # s without a valid frame: link lost (the backend raises)
      sample_wait: 0.002            # s read() waits for a sample newer than the last; 0: never waits
      reconnect: true               # reopen the link after a loss (the motor stays off until activate)
      reconnect_period: 0.2         # s between reconnect attempts
      device_watchdog_timeout: 0.05 # s: the board disables the motor without a valid command this long
      stamp: host                   # RobotState.t: host (caller's clock) | device (board's clock)
      counts_per_m: 100000.0        # calibration: leg encoder counts per metre
      leg_offset: 0.0               # calibration: leg length at encoder count 0 (m)
      loadcell_n_per_count: 0.001   # calibration: load cell N per ADC count
      loadcell_bias: 50000.0        # calibration: load cell ADC counts at zero load (tare)
      imu_scale: 0.001              # calibration: IMU m/s^2 per count
      imu_bias: 0.0                 # calibration: IMU bias (m/s^2)
      imu_dv_scale: 0.000001        # calibration: IMU delta-velocity m/s per count (protocol v2)
      gravity: 9.81                 # local g for the IMU
      sensors: estimated            # estimated (encoder, load cell, IMU) | ideal (emulator: true states)
      contact_on: 5.0               # estimator: load cell N above which the toe is on the ground
      contact_off: 2.0              # ... and below which it has left (hysteresis)
      ground_model: compliant       # toe height in stance: compliant (from the load cell) | rigid (0)
      ground_k: 10000.0             # compliant ground: stiffness (N/m)
      ground_r: 40.0                # compliant ground: damping (N s/m)
      leg_rate_tau: 0.001           # s: leg-rate low-pass (toe velocity in flight lags by this)
      velocity_blend_tau: 0.02      # s: stance body velocity pulled to the leg kinematics
      initial_toe_height: 0.0       # m: toe height if the robot starts in the air (a drop rig)
      initial_velocity: 0.0         # m/s at the first sample (0: at rest; the paper's hop: -4 pi A f)
    emulator:                       # hopper emulate / device_emulator: the board, emulated
      transport: serial             # serial (a pty pair, prints the path) | udp (127.0.0.1)
      udp_port: 0                   # 0: any free port (printed)
      clock: free                   # free (own clock at timing.control_rate_hz) | sync (a period per command)
      release: on_enable            # the robot is held until the motor is first enabled | at_start
      encoder_counts_per_m: 100000.0
      loadcell_n_per_count: 0.001
      loadcell_bias: 50000.0
      loadcell_noise: 0.2           # N, standard deviation
      imu_scale: 0.001
      imu_noise: 0.05               # m/s^2, standard deviation
      imu_bias: 0.0
      imu_dv_scale: 0.000001
      latency: 0.0                  # s, one way, both directions
      drop_rate: 0.001              # share of frames lost, each direction
      corrupt_rate: 0.001           # share of frames with one bit flipped, each direction
      seed: 1
      truth: ""                     # npz of the ground truth written at exit ("" : none)
