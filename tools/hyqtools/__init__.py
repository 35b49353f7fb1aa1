"""hyqtools: the host-side Python tools of the HyQ reflex-locomotion controller.

`make venv` puts this package on the project venv's path (hyqtools.pth); run a
tool as `.venv/bin/python -m hyqtools.NAME` (each tool with a command line has
a main(argv=None) returning its exit status).  Modules:

  hyq_log       read a trial log (LCM event log) into numpy; CSV export
  hyq_metrics   gait, phase-slip and fall metrics from a log
  plot_trial    the figures of one trial
  campaign      run grids of trials in parallel, tables and figures
  campaign_stats   failures, bootstrap intervals, Fisher's exact test (one definition)
  campaign_report  several campaigns (conditions) in one table and one figure
  sweep_report  figures of a sweep campaign
  fault_table   one trial per fault kind, the table of docs/faults.md
  can_inspect   decode and check CAN traffic against hal/can/hyq.dbc
  hyq_rerun     a trial in the Rerun viewer: .rrd recordings, the live stream of hyq_ctrl --rerun
  hyq_mcap      a trial as an MCAP file for Foxglove
  render_trial  a trial (or several side by side) as a video, headless
  hyq_model     the robot as the viewers draw it (visual URDF, forward kinematics)
  hil_check     checks of a hardware-in-the-loop run (make hil)
  hyq_progress  the progress line the tools print on a terminal
  paths         where the repository's files are
"""
