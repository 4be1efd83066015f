"""The process runtime over Zenoh: key space, wire messages, node, router, session options.

`keys` and `wire` are pure (no zenoh import) so that the recorder, the feeds
and the tests can use them without a session; `node`, `router` and
`zenoh_io` are the only modules of `broadcaster` that import zenoh.
"""
