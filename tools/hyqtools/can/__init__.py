"""The HyQ bus seen from the host, one concern per module: the DBC (dbc), the E2E checks (e2e),
frame authentication and the session key (auth), the sessions of a capture (session), bit timing on the wire (wire), the DBC's bus-load budget (budget),
the receiver's checks of a capture (inspector), captures and logs (capture) and their report
(report).  The command line is hyqtools.can_inspect."""
