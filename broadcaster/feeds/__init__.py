"""ADS-B tool feeds: the wire formats (Beast, AVR, SBS), the TCP feed server,
and ingest and replay of frames onto a run's bus.

Importing this package imports no zenoh: the process shells that connect a
server or an ingester to a session do so themselves.
"""
