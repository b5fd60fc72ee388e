"""rosbag2 (MCAP) bags of trials, written and read with the rosbags library, without ROS.

recorder.py writes them (raw CDR in, self-describing), reader.py opens them and deserializes
any topic, series.py turns /sim/swarm_state and the robots' /status into arrays (with
swarm_state_cdr.py's fast decoder), recovery.py rebuilds a bag whose recorder was killed, and
typestore.py holds our message types for rosbags. Every failure is a BagError (errors.py).
"""

from sbot_core.bags.errors import BagError
from sbot_core.bags.reader import iter_messages, open_bag
from sbot_core.bags.recorder import BagRecorder
from sbot_core.bags.recovery import recover_bag, RecoveryReport
from sbot_core.bags.series import read_statuses, read_swarm_states, read_timeline, SwarmSeries

__all__ = ['BagError', 'BagRecorder', 'iter_messages', 'open_bag', 'read_statuses',
           'read_swarm_states', 'read_timeline', 'recover_bag', 'RecoveryReport',
           'SwarmSeries']
