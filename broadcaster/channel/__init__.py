"""The channel between transmitters and receivers.

`ChannelModel` (in `loss`): seeded loss, latency and position noise.
"""

from broadcaster.channel.loss import ChannelModel

__all__ = ["ChannelModel"]
