"""The inspection's report as text, the DBC's budget as text, and signals plotted over time."""
import sys

from hyqtools.can.budget import dbc_budget
from hyqtools.can.dbc import bitrate, fd_bitrate, mac_length


def print_report(r, out=sys.stdout):
    w = out.write
    fm = r["format"]
    w("%d frames over %.3f s (%d classic, %d CAN FD of which %d with bit-rate switch): %s bus%s\n"
      % (r["frames"], r["duration_s"], fm.get("classic", 0), fm.get("fd", 0) + fm.get("fd_brs", 0),
         fm.get("fd_brs", 0), r["mode"], "" if r["mode"] != "secured" else _macs(r)))
    for i, s in enumerate(r["sessions"], 1):
        w("session %d (nonces: controller %s, nodes %s): %d frames, %d errors (mac %d, replayed %d)\n"
          % (i, s["nonce_ctrl"] or "not captured", s["nonce_nodes"], s["frames"], s["errors"], s["bad_mac"],
             s["replayed"]))
    w("bus load over the capture's time: %.1f %% (stuff bits counted), %.1f %% worst case, of %d bit/s%s\n"
      % (r["bus_load_pct"], r["bus_load_worst_pct"], r["bitrate"],
         " (data phase %d bit/s)" % r["data_bitrate"] if fm.get("fd_brs") else ""))
    if r["ticks_spanned"]:
        w("%d control ticks spanned (%d SYNC frames): at the nominal 250 Hz the bus load is %.1f %% "
          "(%.1f %% worst-case stuffing)\n" % (r["ticks_spanned"], r["syncs"], r["bus_load_at_250hz_pct"],
                                               r["bus_load_at_250hz_worst_pct"]))
    if r.get("capture_dropped"):
        w("capture: the kernel dropped %d frames before candump read them (candump -d DROPCOUNT): capture loss, "
          "not bus errors (the nodes' own counters decide: hyqtools.hil_check)\n" % r["capture_dropped"])
    if r["lossy"]:
        w("capture LOSSY: %d frames missing (gaps in %d message sequences) -- missing from this capture, "
          "not errors on the bus; the receivers' own counters tell whether they got them\n"
          % (r["missing_frames"], r["counter_gaps"]))
    w("%-16s %5s %9s %9s %5s %5s %5s %6s %5s %5s %5s\n" % ("message", "id", "frames", "rate Hz", "crc", "mac", "stale",
                                                          "replay", "miss", "rep", "len"))
    for m in r["messages"]:
        w("%-16s 0x%03X %9d %9.2f %5d %5d %5d %6d %5d %5d %5d\n" % (
            m["name"], m["id"], m["frames"], m["rate_hz"], m["crc_errors"], m["bad_mac"], m["stale"], m["replayed"],
            m["missing"], m["repeated"], m["bad_length"] + m["wrong_format"]))
    unk = r["unknown_ids"]
    w("unknown ids: %s\n" % (", ".join("%s (%d)" % kv for kv in sorted(unk.items())) if unk else "none"))
    w("errors: %d (crc %d, mac %d, stale %d, replayed %d, repeated %d, wrong length %d, wrong format %d, decode %d, "
      "unknown %d, error frames %d)\n" % (r["errors"], r["crc_errors"], r["bad_mac"], r["stale"], r["replayed"],
                                          r["repeated"], r["bad_length"], r["wrong_format"], r["decode_errors"],
                                          sum(unk.values()), r["error_frames"]))
    if r["mode"] == "secured" and r["mac_checked"] and r["bad_mac"] and r["bad_mac"] >= r["frames"] // 2:
        w("nearly every MAC fails: a wrong key (--bus-auth), not forged traffic%s\n"
          % ("" if r["session_keyed"] else " -- or a capture without its session's handshake (SESSION_CTRL, "
             "SESSION_NODES), whose key cannot be derived without it"))


def _macs(r):
    """What the MAC check of a secured capture was."""
    if not r["mac_checked"]:
        return ", MACs not checked (give --bus-auth KEYFILE)"
    if r["sessions"]:
        return ", MACs checked (each session under the key its handshake gives)"
    return ", MACs checked under the bus key (no session handshake %s)" % (
        "checked: its frames fail" if r["session_keyed"] else "in the capture")


def print_budget(db):
    b = dbc_budget(db)
    print("plain bus, classic CAN at %d bit/s: %.1f %% worst case (stuffing), %.1f %% nominal; worst tick %d bits "
          "= %.1f %%; %d frames, %d bytes per tick"
          % (b["bitrate"], b["load_worst_pct"], b["load_nominal_pct"], b["worst_tick_bits"], b["worst_tick_pct"],
             b["frames_per_tick"], b["bytes_per_tick"]))
    for rate in sorted({bitrate(db), 2000000, fd_bitrate(db), 5000000}):
        s = dbc_budget(db, secured=True, data_rate=rate)
        print("--bus-auth, CAN FD (%d-byte MAC), data phase at %d bit/s%s: %.1f %% worst case, %.1f %% nominal; "
              "worst tick %.0f us = %.1f %%; %d bytes per tick"
              % (mac_length(db), rate, " (no bit-rate switch)" if rate == bitrate(db) else "",
                 s["load_worst_pct"], s["load_nominal_pct"], s["worst_tick_us"], s["worst_tick_pct"],
                 s["bytes_per_tick"]))
    return b


def plot_signals(db, ins, signals, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(len(signals), 1, sharex=True, figsize=(9, 2.2 * len(signals)), squeeze=False)
    t0 = ins.t0 or 0.0
    for ax, s in zip(axes[:, 0], signals):
        ts, vs = ins.plot[s]
        msg, _, sig = s.partition(".")
        unit = db.get_message_by_name(msg).get_signal_by_name(sig).unit or ""
        ax.plot([t - t0 for t in ts], vs, lw=0.8)
        ax.set_ylabel("%s\n[%s]" % (s, unit), fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print("plot: %s" % path)
