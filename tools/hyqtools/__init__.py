"""hyqtools: the host-side Python tools of the HyQ reflex-locomotion controller.

`make venv` installs this package into the project's venv in editable mode (pyproject.toml).
Each application runs as `hyq-NAME` (its entry point, .venv/bin) or as
`.venv/bin/python -m hyqtools.NAME`; each has a main(argv=None) returning its exit status.
Applications:

  hyq_log          what a trial log holds; the log as CSV, Rerun or MCAP
  hyq_metrics      the metrics of a trial recomputed from its log
  hyq_model        the visual URDF the viewers draw
  plot_trial       the figures of one trial
  render_trial     a trial (or several side by side) as a video, headless
  hyq_rerun        a trial in the Rerun viewer: .rrd recordings, the live stream of hyq_ctrl --rerun
  hyq_mcap         a trial as an MCAP file for Foxglove
  campaign         run grids of trials in parallel, tables and figures
  campaign_report  several campaigns (conditions) in one table and one figure
  prereg2_report    pre-registration 2: every cell's verdict, failures by mode, the data kept
  sweep_report     figures of a sweep campaign
  fault_table      one trial per fault kind, the table of docs/faults.md
  physics_study    the physics step's convergence study, by the rule in force
  actuator_limits  the hydraulic actuators' limits against what a trial asked of the joints
  origloop         the authors' network loop, re-implemented and measured (docs/realism.md §4)
  can_inspect      decode and check CAN traffic against hal/can/hyq.dbc
  hil_check        checks of a hardware-in-the-loop run (make hil)

Build steps, run by make as scripts (standard library only):

  gen_robot_params  the firmware's robot constants from the URDF
  merge_json        the benchmarks' JSON files into one

Libraries, under the applications:

  lib        paths, firmware_params, lcm_schema, trial_log, metrics, model, outcome (the one
             definition of a trial's outcome), stats, progress, cli (the one answer to bad input)
  can        dbc, e2e, auth, session, wire, budget, inspector, capture, report
  campaigns  grid, runner, forks, paired, summary, plots
"""
